// Root alignment of adjacent clips on the ground plane: the next clip is turned about the vertical
// (Z) axis and shifted horizontally so that its first frame's heading and ground position equal a
// given reference (the previous clip's last frame). Heights are left alone.
#pragma once
#include "motion/skeleton.h"

namespace choreo::motion {

// Heading (radians) of a root orientation: the yaw of the root's forward (+x) axis in the XY plane.
double heading(const Eigen::Quaterniond& root);

// Rotates `clip` about Z through its first root position so its first heading becomes
// `target_heading`, then translates it so its first root (x, y) is `target_xy`.
void align_root(Motion& clip, const Eigen::Vector2d& target_xy, double target_heading);
// The same, with the reference taken from frame `f` of `previous`.
void align_root_to(Motion& clip, const Motion& previous, int f);

}  // namespace choreo::motion
