// Root alignment: see root_align.h.
#include "motion/root_align.h"

#include <cmath>

namespace choreo::motion {

double heading(const Eigen::Quaterniond& root) {
  const Eigen::Vector3d fwd = root * Eigen::Vector3d::UnitX();
  return std::atan2(fwd.y(), fwd.x());
}

void align_root(Motion& clip, const Eigen::Vector2d& target_xy, double target_heading) {
  if (clip.frames() == 0) return;
  const double turn = target_heading - heading(clip.q(0, 0));
  const Eigen::Quaterniond yaw(Eigen::AngleAxisd(turn, Eigen::Vector3d::UnitZ()));
  const Eigen::Vector3d pivot = clip.root_pos[0];
  const Eigen::Vector3d shift(target_xy.x() - pivot.x(), target_xy.y() - pivot.y(), 0);
  for (int f = 0; f < clip.frames(); ++f) {
    Eigen::Vector3d& p = clip.root_pos[static_cast<size_t>(f)];
    Eigen::Vector3d d = p - pivot;
    d = yaw * d;
    p = pivot + d + shift;
    clip.q(f, 0) = (yaw * clip.q(f, 0)).normalized();
  }
}

void align_root_to(Motion& clip, const Motion& previous, int f) {
  const Eigen::Vector3d& p = previous.root_pos[static_cast<size_t>(f)];
  align_root(clip, Eigen::Vector2d(p.x(), p.y()), heading(previous.q(f, 0)));
}

}  // namespace choreo::motion
