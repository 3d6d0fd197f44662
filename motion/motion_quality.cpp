// Motion-quality measures: see motion_quality.h.
#include "motion/motion_quality.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "motion/root_align.h"

namespace choreo::motion {

namespace {

std::vector<int> contact_joints(const Motion& m, const ContactOptions& opt) {
  std::vector<int> js;
  for (const auto& n : opt.joints) {
    const int j = m.skeleton.find(n);
    if (j < 0) throw std::invalid_argument("foot contact: the skeleton has no joint " + n);
    js.push_back(j);
  }
  return js;
}

// Global positions of frames [first, last] (clamped to the motion): [(last - first + 1) * J].
std::vector<Eigen::Vector3d> positions(const Motion& m, int first, int last) {
  std::vector<Eigen::Vector3d> p;
  p.reserve(static_cast<size_t>(std::max(0, last - first + 1)) * static_cast<size_t>(m.joints()));
  for (int f = first; f <= last; ++f) {
    const auto fk = forward_kinematics(m, f);
    p.insert(p.end(), fk.begin(), fk.end());
  }
  return p;
}

}  // namespace

std::vector<double> floor_levels(const Motion& m, const ContactOptions& opt) {
  const std::vector<int> js = contact_joints(m, opt);
  std::vector<double> floors;
  if (m.frames() == 0) return std::vector<double>(js.size(), 0.0);
  const auto P = forward_kinematics_all(m);
  const size_t J = static_cast<size_t>(m.joints());
  for (int j : js) {
    std::vector<double> h(static_cast<size_t>(m.frames()));
    for (int f = 0; f < m.frames(); ++f) h[static_cast<size_t>(f)] = P[static_cast<size_t>(f) * J + static_cast<size_t>(j)].z();
    std::sort(h.begin(), h.end());
    floors.push_back(h[static_cast<size_t>(0.02 * static_cast<double>(h.size() - 1))]);
  }
  return floors;
}

Pooled foot_skating(const Motion& m, int first, int last, const std::vector<double>& floor_mm, const ContactOptions& opt) {
  return foot_skating(m, m, first, last, floor_mm, opt);
}

Pooled foot_skating(const Motion& m, const Motion& contact_from, int first, int last, const std::vector<double>& floor_mm,
                    const ContactOptions& opt) {
  const std::vector<int> js = contact_joints(m, opt);
  if (floor_mm.size() != js.size()) throw std::invalid_argument("foot_skating: one floor level per contact joint is needed");
  if (contact_from.frames() != m.frames() || contact_from.joints() != m.joints())
    throw std::invalid_argument("foot_skating: the contact motion differs in frames or joints");
  first = std::max(0, first), last = std::min(m.frames() - 1, last);
  Pooled r;
  if (last <= first) return r;
  const auto P = positions(m, first, last);
  const auto C = &contact_from == &m ? P : positions(contact_from, first, last);
  const size_t J = static_cast<size_t>(m.joints());
  auto horizontal_speed = [&](const std::vector<Eigen::Vector3d>& X, int f, size_t j) {
    const Eigen::Vector3d& a = X[static_cast<size_t>(f) * J + j];
    const Eigen::Vector3d& b = X[static_cast<size_t>(f + 1) * J + j];
    return std::hypot(b.x() - a.x(), b.y() - a.y()) * m.fps;
  };
  for (size_t k = 0; k < js.size(); ++k) {
    const size_t j = static_cast<size_t>(js[k]);
    const double top = floor_mm[k] + opt.height_mm;
    for (int f = 0; f < last - first; ++f) {
      if (C[static_cast<size_t>(f) * J + j].z() > top || C[static_cast<size_t>(f + 1) * J + j].z() > top) continue;
      if (horizontal_speed(C, f, j) > opt.speed_mm_s) continue;
      r.sum += horizontal_speed(P, f, j);
      r.count++;
    }
  }
  return r;
}

Pooled jerk(const Motion& m, int first, int last) {
  first = std::max(0, first), last = std::min(m.frames() - 1, last);
  Pooled r;
  if (last - first < 3) return r;
  const auto P = positions(m, first, last);
  const size_t J = static_cast<size_t>(m.joints());
  const double scale = m.fps * m.fps * m.fps / 1000.0;  // mm/frame^3 -> m/s^3
  for (int f = 0; f + 3 <= last - first; ++f)
    for (size_t j = 0; j < J; ++j) {
      auto at = [&](int i) -> const Eigen::Vector3d& { return P[static_cast<size_t>(f + i) * J + j]; };
      r.sum += (at(3) - 3 * at(2) + 3 * at(1) - at(0)).norm() * scale;
      r.count++;
    }
  return r;
}

double heading_error_deg(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  const double d = std::remainder(heading(a) - heading(b), 2 * M_PI);
  return std::abs(d) * 180.0 / M_PI;
}

}  // namespace choreo::motion
