// Motion metrics: see metrics.h.
#include "motion/metrics.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "motion/quat.h"

namespace choreo::motion {

GeodesicReport geodesic_distance(const Motion& a, const Motion& b) {
  if (a.frames() != b.frames() || a.joints() != b.joints()) throw std::invalid_argument("geodesic_distance: motions differ in frames or joints");
  const int F = a.frames(), J = a.joints();
  GeodesicReport r;
  r.per_frame_joint.resize(static_cast<size_t>(F) * static_cast<size_t>(J));
  r.per_joint_mean.assign(static_cast<size_t>(J), 0.0);
  for (int f = 0; f < F; ++f)
    for (int j = 0; j < J; ++j) {
      const double d = geodesic(a.q(f, j), b.q(f, j));
      r.per_frame_joint[static_cast<size_t>(f) * J + j] = d;
      r.per_joint_mean[static_cast<size_t>(j)] += d / std::max(1, F);
      r.mean += d;
    }
  if (F * J > 0) r.mean /= F * J;
  return r;
}

FootSlideReport foot_sliding(const Motion& m, const FootSlideOptions& opt) {
  const int F = m.frames();
  std::vector<int> js;
  for (const auto& n : opt.joints) {
    const int j = m.skeleton.find(n);
    if (j < 0) throw std::invalid_argument("foot_sliding: the skeleton has no joint " + n);
    js.push_back(j);
  }
  const auto P = forward_kinematics_all(m);
  const size_t J = static_cast<size_t>(m.joints());
  FootSlideReport r;
  double total = 0;
  long total_n = 0;
  for (int j : js) {
    std::vector<double> h;
    for (int f = 0; f < F; ++f) h.push_back(P[static_cast<size_t>(f) * J + static_cast<size_t>(j)].z());
    double floor = 0;
    if (!h.empty()) {
      std::vector<double> s = h;
      std::sort(s.begin(), s.end());
      floor = s[static_cast<size_t>(0.02 * (s.size() - 1))];
    }
    double sum = 0;
    int n = 0;
    for (int f = 0; f + 1 < F; ++f) {
      // Contact over the step f -> f+1: both ends near the floor.
      if (h[static_cast<size_t>(f)] > floor + opt.contact_height_mm || h[static_cast<size_t>(f + 1)] > floor + opt.contact_height_mm) continue;
      const Eigen::Vector3d d = P[static_cast<size_t>(f + 1) * J + static_cast<size_t>(j)] - P[static_cast<size_t>(f) * J + static_cast<size_t>(j)];
      sum += std::hypot(d.x(), d.y()) * m.fps;
      ++n;
    }
    r.per_joint_mm_s.push_back(n ? sum / n : 0.0);
    r.contact_frames.push_back(n);
    total += sum;
    total_n += n;
  }
  r.mean_mm_s = total_n ? total / static_cast<double>(total_n) : 0.0;
  return r;
}

double beat_alignment_score(const std::vector<double>& kin, const std::vector<double>& music, double sigma, bool music_to_kinematic) {
  const std::vector<double>& from = music_to_kinematic ? music : kin;
  const std::vector<double>& to = music_to_kinematic ? kin : music;
  if (from.empty() || to.empty()) return 0;
  if (!(sigma > 0)) throw std::invalid_argument("beat_alignment_score: sigma must be > 0");
  double s = 0;
  for (double t : from) {
    double d = 1e300;
    for (double u : to) d = std::min(d, std::abs(t - u));
    s += std::exp(-d * d / (2 * sigma * sigma));
  }
  return s / static_cast<double>(from.size());
}

BoneLengthReport bone_length_constancy(const Skeleton& s, const std::vector<Eigen::Vector3d>& P, int F) {
  const size_t J = static_cast<size_t>(s.size());
  if (P.size() != static_cast<size_t>(F) * J) throw std::invalid_argument("bone_length_constancy: positions size mismatch");
  BoneLengthReport r;
  r.bones = bones(s);
  for (auto [j, p] : r.bones) {
    std::vector<double> L(static_cast<size_t>(F));
    double sum = 0, var = 0;
    for (int f = 0; f < F; ++f) {
      L[static_cast<size_t>(f)] = (P[static_cast<size_t>(f) * J + static_cast<size_t>(j)] - P[static_cast<size_t>(f) * J + static_cast<size_t>(p)]).norm();
      sum += L[static_cast<size_t>(f)];
    }
    const double mean = F ? sum / F : 0;
    for (double l : L) var += (l - mean) * (l - mean) / F;  // two passes: no cancellation
    r.mean_mm.push_back(mean);
    r.std_mm.push_back(std::sqrt(var));
    if (mean > 1e-9) r.max_relative_std = std::max(r.max_relative_std, std::sqrt(var) / mean);
  }
  return r;
}

}  // namespace choreo::motion
