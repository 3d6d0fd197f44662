// Kinematic beats: the moments a dancer's limbs slow to a near stop, the local minima of limb speed
// after Gaussian smoothing (as in Kim et al. 2003's motion beats and Li et al. 2021's kinematic
// beats). Limb speed is the summed world-space speed of the four limb ends (hands and ankles).
// Also the per-clip beat anchors the time warp uses.
//
// Units: frames (may be fractional), speeds in mm per frame.
#pragma once
#include <vector>

#include "motion/skeleton.h"

namespace choreo::motion {

struct KinematicBeatOptions {
  double smooth_sigma_frames = 4;  // 0.05 s at 80 fps
  int min_separation_frames = 8;   // 0.1 s: closer minima keep the lower one
};

// [F] smoothed limb speed (mm/frame) of a motion on the dance skeleton (joints found by name:
// LeftHand, RightHand, LeftFoot, RightFoot; any missing one is skipped).
std::vector<double> limb_speed(const Motion& m, double smooth_sigma_frames);
// Frames of the local minima of the smoothed limb speed, ascending.
std::vector<double> kinematic_beats(const Motion& m, const KinematicBeatOptions& opt = {});

// The clip positions (frames) that the clip's `beats` musical beats fall on: beats + 1 anchors,
// the first at frame 0 and the last at frames - 1; each inner anchor is the kinematic beat nearest
// its nominal (uniform) position if one lies within `tolerance` of a beat period, else the nominal.
std::vector<double> beat_anchors(const std::vector<double>& kin_beats, int frames, int beats, double tolerance = 0.3);

}  // namespace choreo::motion
