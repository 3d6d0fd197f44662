// Motion-quality measures of a transition (stage-2 evaluation): foot skating with contact from
// foot height and speed, jerk of the joints' global positions, and the root heading error. Each
// returns a sum and a count so that many gaps pool into one mean.
//
// Units: the motion is in mm at m.fps (skeleton.h); skating comes out in mm/s, jerk in m/s^3,
// headings in degrees. Dims: F frames, J joints.
#pragma once
#include <string>
#include <vector>

#include "motion/skeleton.h"

namespace choreo::motion {

// A mean that pools: sum of values and their count.
struct Pooled {
  double sum = 0;
  long count = 0;
  void add(const Pooled& o) { sum += o.sum, count += o.count; }
  double mean() const { return count ? sum / static_cast<double>(count) : 0.0; }
};

// A foot joint is in contact over the step f -> f+1 when its height is within `height_mm` of its
// floor level at both ends and its horizontal speed over the step is below `speed_mm_s` (a foot
// that sweeps fast just above the floor is swinging, not planted). The thresholds were chosen from
// the captures' own height and speed distributions: see docs/models.md, "Stage 2 — evaluation".
struct ContactOptions {
  std::vector<std::string> joints = {"LeftFoot", "RightFoot", "LeftToe", "RightToe"};
  double height_mm = 40;
  double speed_mm_s = 500;
};

// [joints.size()] the floor level of each contact joint: the 2nd-percentile height over the
// motion (robust to the odd low frame). Throws naming a joint the skeleton lacks.
std::vector<double> floor_levels(const Motion& m, const ContactOptions& opt = {});

// Skating over the steps f -> f+1 with first <= f and f + 1 <= last (frames of m): the summed
// horizontal speed (mm/s) of every contact joint over its contact steps, and their count.
Pooled foot_skating(const Motion& m, int first, int last, const std::vector<double>& floor_mm, const ContactOptions& opt = {});
// The same with the contacts taken from `contact_from` (same skeleton and frames), e.g. the
// ground truth: m's feet are scored wherever the truth's were planted, at whatever speed m moves
// them there, so a method cannot leave the count by sliding faster than the contact limit.
Pooled foot_skating(const Motion& m, const Motion& contact_from, int first, int last, const std::vector<double>& floor_mm,
                    const ContactOptions& opt = {});

// Jerk: |p[f+3] - 3 p[f+2] + 3 p[f+1] - p[f]| * fps^3 of every joint's global position, in m/s^3,
// for each stencil [f, f+3] inside [first, last]; summed over joints and stencils, with the count.
Pooled jerk(const Motion& m, int first, int last);

// Absolute difference of two root orientations' headings (yaw of +x about Z), in degrees, 0..180.
double heading_error_deg(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b);

}  // namespace choreo::motion
