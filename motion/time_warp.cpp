// Pose sampling and beat time warping: see time_warp.h.
#include "motion/time_warp.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "motion/quat.h"

namespace choreo::motion {

void sample_pose(const Motion& m, double pos, Motion& out, int out_f) {
  const int F = m.frames(), J = m.joints();
  if (F == 0) throw std::invalid_argument("sample_pose: empty motion");
  pos = std::clamp(pos, 0.0, static_cast<double>(F - 1));
  const int a = static_cast<int>(std::floor(pos)), b = std::min(F - 1, a + 1);
  const double t = pos - a;
  out.root_pos[static_cast<size_t>(out_f)] = (1 - t) * m.root_pos[static_cast<size_t>(a)] + t * m.root_pos[static_cast<size_t>(b)];
  for (int j = 0; j < J; ++j) out.q(out_f, j) = t == 0 ? m.q(a, j) : slerp(m.q(a, j), m.q(b, j), t);
}

Motion resample_range(const Motion& m, double first, int count) {
  Motion out;
  out.skeleton = m.skeleton;
  out.fps = m.fps;
  out.resize(count);
  for (int i = 0; i < count; ++i) sample_pose(m, first + i, out, i);
  return out;
}

Motion time_warp(const Motion& clip, const std::vector<double>& anchors, const std::vector<double>& targets, double fps_out,
                 double first_time, int count) {
  if (anchors.size() != targets.size() || anchors.size() < 2) throw std::invalid_argument("time_warp: need matching anchors and targets (>= 2)");
  for (size_t k = 1; k < anchors.size(); ++k)
    if (!(anchors[k] > anchors[k - 1]) || !(targets[k] > targets[k - 1])) throw std::invalid_argument("time_warp: anchors and targets must increase");
  if (!(fps_out > 0) || count < 0) throw std::invalid_argument("time_warp: bad output rate or count");
  Motion out;
  out.skeleton = clip.skeleton;
  out.fps = fps_out;
  out.resize(count);
  size_t k = 0;
  for (int i = 0; i < count; ++i) {
    const double t = first_time + i / fps_out;
    double pos;
    if (t <= targets.front()) {
      pos = anchors.front();
    } else if (t >= targets.back()) {
      pos = anchors.back();
    } else {
      while (k + 2 < targets.size() && t >= targets[k + 1]) ++k;
      const double u = (t - targets[k]) / (targets[k + 1] - targets[k]);
      pos = anchors[k] + u * (anchors[k + 1] - anchors[k]);
    }
    sample_pose(clip, pos, out, i);
  }
  // Keep quaternion signs continuous for consumers that interpolate components.
  for (int i = 1; i < count; ++i)
    for (int j = 0; j < out.joints(); ++j) out.q(i, j) = align_sign(out.q(i, j), out.q(i - 1, j));
  return out;
}

}  // namespace choreo::motion
