// The skeleton solver and its FK check: see solver.h.
#include "motion/solver.h"

#include <algorithm>
#include <stdexcept>

#include "motion/c3d.h"
#include "motion/quat.h"
#include "motion/segment_frames.h"

namespace choreo::motion {
namespace {

double median(std::vector<double>& v) {
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

}  // namespace

std::vector<JointError> fk_errors(const Motion& m, const std::vector<Eigen::Vector3d>& targets) {
  const int F = m.frames(), J = m.joints();
  if (targets.size() != static_cast<size_t>(F) * static_cast<size_t>(J)) throw std::invalid_argument("fk_errors: target size mismatch");
  std::vector<JointError> e(static_cast<size_t>(J));
  for (int f = 0; f < F; ++f) {
    const auto p = forward_kinematics(m, f);
    for (int j = 0; j < J; ++j) {
      const double d = (p[static_cast<size_t>(j)] - targets[static_cast<size_t>(f) * J + j]).norm();
      JointError& je = e[static_cast<size_t>(j)];
      je.mean_mm += d;
      if (d > je.max_mm) { je.max_mm = d; je.worst_frame = f; }
    }
  }
  for (auto& je : e) je.mean_mm /= std::max(1, F);
  return e;
}

SolvedCapture solve_markers(MarkerData markers, const SolveOptions& opt) {
  SolvedCapture out;
  out.rejected_samples = reject_spikes(markers, opt.gaps);
  out.long_gaps = fill_gaps(markers, opt.gaps);
  for (GapReport& r : substitute_absent_markers(markers)) out.long_gaps.push_back(std::move(r));
  out.centres = compute_joint_centres(markers, opt.body);
  const std::vector<Eigen::Quaterniond> G = compute_segment_frames(markers, out.centres);
  const int F = markers.frames, J = kJointCount;

  Motion& mo = out.motion;
  mo.skeleton = dance_skeleton_topology();
  mo.fps = markers.rate_hz;
  mo.resize(F);
  auto g = [&](int f, int j) -> const Eigen::Quaterniond& { return G[static_cast<size_t>(f) * J + j]; };

  // Constant offsets: per-axis medians of the parent-frame bone vectors.
  std::vector<double> xs(static_cast<size_t>(F)), ys(xs), zs(xs);
  for (int j = 1; j < J; ++j) {
    const int p = mo.skeleton.parents[static_cast<size_t>(j)];
    for (int f = 0; f < F; ++f) {
      const Eigen::Vector3d v = g(f, p).conjugate() * (out.centres.at(f, j) - out.centres.at(f, p));
      xs[static_cast<size_t>(f)] = v.x(); ys[static_cast<size_t>(f)] = v.y(); zs[static_cast<size_t>(f)] = v.z();
    }
    mo.skeleton.offsets[static_cast<size_t>(j)] = {median(xs), median(ys), median(zs)};
  }
  // End sites: top of the head, the finger markers, the toe tips (5 cm past the toe markers).
  mo.skeleton.end_sites[kHead] = {0, 0, 100};
  for (int s = 0; s < 2; ++s) {
    const int hand = s == 0 ? kLHand : kRHand;
    for (int f = 0; f < F; ++f) {
      const Eigen::Vector3d v = g(f, hand).conjugate() * (out.centres.finger[static_cast<size_t>(f) * 2 + s] - out.centres.at(f, hand));
      xs[static_cast<size_t>(f)] = v.x(); ys[static_cast<size_t>(f)] = v.y(); zs[static_cast<size_t>(f)] = v.z();
    }
    mo.skeleton.end_sites[static_cast<size_t>(hand)] = {median(xs), median(ys), median(zs)};
  }
  mo.skeleton.end_sites[kLToe] = {50, 0, 0};
  mo.skeleton.end_sites[kRToe] = {50, 0, 0};

  // Local rotations, sign-continuous in time.
  for (int f = 0; f < F; ++f) {
    mo.root_pos[static_cast<size_t>(f)] = out.centres.at(f, kHips);
    for (int j = 0; j < J; ++j) {
      const int p = mo.skeleton.parents[static_cast<size_t>(j)];
      Eigen::Quaterniond q = p < 0 ? g(f, j) : Eigen::Quaterniond(g(f, p).conjugate() * g(f, j));
      q.normalize();
      if (f > 0) q = align_sign(q, mo.q(f - 1, j));
      else if (q.w() < 0) q = Eigen::Quaterniond(-q.w(), -q.x(), -q.y(), -q.z());
      mo.q(f, j) = q;
    }
  }
  out.fk_error = fk_errors(mo, out.centres.pos);
  return out;
}

SolvedCapture solve_c3d(const std::string& path, const SolveOptions& opt) {
  const C3dFile c = read_c3d(path);
  MarkerData markers = extract_markers(c);
  SolvedCapture s;
  try {
    s = solve_markers(std::move(markers), opt);
  } catch (const std::exception& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
  s.path = path;
  return s;
}

}  // namespace choreo::motion
