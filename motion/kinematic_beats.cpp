// Kinematic beats and beat anchors: see kinematic_beats.h.
#include "motion/kinematic_beats.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace choreo::motion {

std::vector<double> limb_speed(const Motion& m, double sigma) {
  const int F = m.frames();
  std::vector<int> ends;
  for (const char* n : {"LeftHand", "RightHand", "LeftFoot", "RightFoot"})
    if (int j = m.skeleton.find(n); j >= 0) ends.push_back(j);
  std::vector<double> raw(static_cast<size_t>(F), 0.0);
  if (F < 2 || ends.empty()) return raw;
  std::vector<std::vector<Eigen::Vector3d>> p(static_cast<size_t>(F));
  for (int f = 0; f < F; ++f) p[static_cast<size_t>(f)] = forward_kinematics(m, f);
  for (int f = 0; f < F; ++f) {
    const int a = std::max(0, f - 1), b = std::min(F - 1, f + 1);
    for (int j : ends) raw[static_cast<size_t>(f)] += (p[static_cast<size_t>(b)][static_cast<size_t>(j)] - p[static_cast<size_t>(a)][static_cast<size_t>(j)]).norm() / (b - a);
  }
  if (sigma <= 0) return raw;
  const int r = static_cast<int>(std::ceil(3 * sigma));
  std::vector<double> out(static_cast<size_t>(F), 0.0);
  for (int f = 0; f < F; ++f) {
    double s = 0, w = 0;
    for (int k = -r; k <= r; ++k) {
      const int g = std::clamp(f + k, 0, F - 1);  // edges: repeat the end samples
      const double wk = std::exp(-0.5 * k * k / (sigma * sigma));
      s += wk * raw[static_cast<size_t>(g)];
      w += wk;
    }
    out[static_cast<size_t>(f)] = s / w;
  }
  return out;
}

std::vector<double> kinematic_beats(const Motion& m, const KinematicBeatOptions& opt) {
  const std::vector<double> s = limb_speed(m, opt.smooth_sigma_frames);
  const int F = static_cast<int>(s.size());
  std::vector<int> minima;
  for (int f = 1; f + 1 < F; ++f) {
    if (!(s[static_cast<size_t>(f)] <= s[static_cast<size_t>(f - 1)] && s[static_cast<size_t>(f)] < s[static_cast<size_t>(f + 1)])) continue;
    if (!minima.empty() && f - minima.back() < opt.min_separation_frames) {
      if (s[static_cast<size_t>(f)] < s[static_cast<size_t>(minima.back())]) minima.back() = f;
      continue;
    }
    minima.push_back(f);
  }
  // Refine each minimum to sub-frame precision with a parabola through its neighbours.
  std::vector<double> out;
  for (int f : minima) {
    const double a = s[static_cast<size_t>(f - 1)], b = s[static_cast<size_t>(f)], c = s[static_cast<size_t>(f + 1)];
    const double den = a - 2 * b + c;
    out.push_back(f + (den > 1e-12 ? std::clamp(0.5 * (a - c) / den, -0.5, 0.5) : 0.0));
  }
  return out;
}

std::vector<double> beat_anchors(const std::vector<double>& kin, int frames, int beats, double tolerance) {
  if (beats <= 0 || frames < 2) throw std::invalid_argument("beat_anchors: need beats > 0 and at least 2 frames");
  const double period = (frames - 1) / static_cast<double>(beats);
  std::vector<double> a(static_cast<size_t>(beats) + 1);
  a[0] = 0;
  a[static_cast<size_t>(beats)] = frames - 1;
  for (int k = 1; k < beats; ++k) {
    const double nominal = k * period;
    double best = nominal, best_d = tolerance * period;
    for (double b : kin)
      if (std::abs(b - nominal) < best_d) { best_d = std::abs(b - nominal); best = b; }
    a[static_cast<size_t>(k)] = best;
  }
  // Keep the anchors strictly increasing (two nominal beats may grab neighbouring minima).
  for (int k = 1; k < beats; ++k)
    if (a[static_cast<size_t>(k)] <= a[static_cast<size_t>(k - 1)] + 1e-3 || a[static_cast<size_t>(k)] >= a[static_cast<size_t>(beats)])
      a[static_cast<size_t>(k)] = k * period;
  return a;
}

}  // namespace choreo::motion
