// Motion metrics: geodesic rotation distance per joint and frame (the measure of ChoreoNet's
// Tables 2-3), foot sliding, the beat alignment score and bone-length constancy.
//
// Units: radians, mm, seconds. Dims: F frames, J joints.
#pragma once
#include <string>
#include <vector>

#include "motion/skeleton.h"

namespace choreo::motion {

struct GeodesicReport {
  std::vector<double> per_frame_joint;  // [F*J] radians, 2 acos |<q_a, q_b>| of the local rotations
  std::vector<double> per_joint_mean;   // [J]
  double mean = 0;                      // over all frames and joints
};
// a and b must have the same skeleton size and frame count.
GeodesicReport geodesic_distance(const Motion& a, const Motion& b);

struct FootSlideOptions {
  std::vector<std::string> joints = {"LeftToe", "RightToe", "LeftFoot", "RightFoot"};
  double contact_height_mm = 30;  // within this of the joint's floor level (its 2nd-percentile height)
};
struct FootSlideReport {
  std::vector<double> per_joint_mm_s;  // mean horizontal speed over the joint's contact frames
  std::vector<int> contact_frames;
  double mean_mm_s = 0;  // over all contact frames of all the joints
};
// Foot sliding: horizontal (XY) speed of the feet while they touch the ground.
FootSlideReport foot_sliding(const Motion& m, const FootSlideOptions& opt = {});

// Beat alignment score of Li et al. 2021 ("AI Choreographer", AIST++): the mean over kinematic
// beats of exp(-d^2 / (2 sigma^2)), d the distance to the nearest music beat (seconds). Their
// sigma is 3 frames at 60 fps = 0.05 s. With `music_to_kinematic` the roles swap (the variant of
// Siyao et al. 2022, Bailando). Empty inputs score 0.
double beat_alignment_score(const std::vector<double>& kinematic_beats_s, const std::vector<double>& music_beats_s, double sigma_s = 0.05,
                            bool music_to_kinematic = false);

struct BoneLengthReport {
  std::vector<std::pair<int, int>> bones;  // (joint, parent)
  std::vector<double> mean_mm, std_mm;     // per bone
  double max_relative_std = 0;             // max over bones of std / mean
};
// Bone lengths over frames from global joint positions [F*J] of skeleton s.
BoneLengthReport bone_length_constancy(const Skeleton& s, const std::vector<Eigen::Vector3d>& positions, int frames);

}  // namespace choreo::motion
