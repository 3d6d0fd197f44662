// Segment orientations of the dance skeleton from marker triplets, frame by frame. Each joint's
// segment (the bone from that joint to its child) gets an orthonormal frame whose primary axis runs
// along the bone and whose secondary axis comes from a marker pair on the segment, chosen so that
// the identity orientation is a standing, palms-forward T-pose: x forward, y left, z up; the arm
// bones lie along +y (left) or -y (right), the leg bones along -z, the foot along +x.
//
// Dims: F frames, J = kJointCount. Rotations map segment coordinates to the lab frame.
#pragma once
#include <vector>

#include <Eigen/Geometry>

#include "motion/joint_centres.h"
#include "motion/markers.h"

namespace choreo::motion {

// [F*J] global segment rotations. A degenerate marker configuration in some frame reuses the
// previous frame's secondary axis.
std::vector<Eigen::Quaterniond> compute_segment_frames(const MarkerData& m, const JointCentres& jc);

}  // namespace choreo::motion
