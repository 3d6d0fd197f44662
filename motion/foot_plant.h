// Foot planting: a clean-up pass over a synthesised stretch of motion (a transition) that holds
// each foot still where the motion itself puts it on the floor, by two-bone inverse kinematics on
// the leg. It is the classical remedy for foot skating after blending or inpainting.
//
// Algorithm, per leg (Thigh → Shank → Foot; the Toe rides on the Foot) over frames [first, last]:
//   1. The foot is planted at frame f when its ankle is within height_mm of its floor
//      level and moves slower than plant_speed_mm_s (central difference). Runs of planted frames
//      shorter than min_frames are ignored.
//   2. Each run gets one anchor: the ankle's horizontal position and the foot's global rotation at
//      the frame next to the run outside [first, last] if the run touches that edge (so the
//      stretch meets its context without a jump), else at the run's middle frame. A run that
//      touches both edges is held only if the two edges' ankles agree within height_mm
//      horizontally (else the foot did travel).
//   3. Frame by frame, the ankle's target is its own position moved toward the anchor (height
//      unchanged) by a weight that is 1 inside the run and ramps to 0 over `ramp` frames on each
//      side (within [first, last]); the foot's global rotation is slerped toward the anchor's by
//      the same weight.
//   4. Two-bone IK reaches the target: the knee (Shank) bends about its current bending axis to
//      the length the law of cosines asks for, then the hip (Thigh) turns the leg onto the target;
//      a target out of reach stops the leg just short of straight.
// Only joint rotations of the legs change (bone lengths, the root and every other joint are kept).
#pragma once
#include <vector>

#include "motion/motion_quality.h"
#include "motion/skeleton.h"

namespace choreo::motion {

struct FootPlantOptions {
  double height_mm = 40;           // an ankle within this height of its floor level is low (ContactOptions')
  double plant_speed_mm_s = 1500;  // ankle speed below which a low foot counts as planted
  int min_frames = 4;              // shorter runs are left alone
  int ramp = 6;                    // frames over which the hold fades in and out
};

// Plants the feet of m over frames [first, last] (1 <= first <= last < frames − 1: the stretch
// needs a context frame on each side). floor_mm: the floor level of LeftFoot and RightFoot (mm),
// e.g. from floor_levels with joints {"LeftFoot", "RightFoot"}. Returns the number of held runs.
// Throws std::invalid_argument if the skeleton lacks the leg joints or the range is bad.
int plant_feet(Motion& m, int first, int last, const std::vector<double>& floor_mm, const FootPlantOptions& opt = {});

// The floor levels of LeftFoot and RightFoot over the whole of m, as plant_feet takes them.
std::vector<double> ankle_floor_levels(const Motion& m);

// Two-bone IK on frame f: turns joints `upper` (hip) and `mid` (knee) so that joint `end` (ankle)
// reaches `target` (mm, world), then sets `end`'s global rotation to `end_rotation`. Exposed for tests.
void two_bone_ik(Motion& m, int f, int upper, int mid, int end, const Eigen::Vector3d& target,
                 const Eigen::Quaterniond& end_rotation);

}  // namespace choreo::motion
