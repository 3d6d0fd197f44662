// Sampling a motion between frames and warping its time: rotations by slerp, the root by lerp.
// time_warp moves a clip's beat anchors (clip frames) onto target beat times (seconds) with a
// piecewise-linear time map, resampling at the output frame rate.
#pragma once
#include <vector>

#include "motion/skeleton.h"

namespace choreo::motion {

// Pose at fractional frame `pos` (clamped to [0, F-1]) written into frame `out_f` of `out`
// (same skeleton).
void sample_pose(const Motion& m, double pos, Motion& out, int out_f);
// Frames first, first+1, ... (count of them) at fractional start `first`.
Motion resample_range(const Motion& m, double first, int count);

// Output frame i is at time t = first_time + i / fps_out (count frames). Between targets[k] and
// targets[k+1] (seconds) the clip position runs linearly from anchors[k] to anchors[k+1] (frames);
// before the first target / after the last it holds the end pose. anchors and targets must have the
// same size >= 2 and increase strictly.
Motion time_warp(const Motion& clip, const std::vector<double>& anchors, const std::vector<double>& targets, double fps_out,
                 double first_time, int count);

}  // namespace choreo::motion
