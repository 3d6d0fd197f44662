// The skeleton solver: C3D markers -> the 21-joint dance skeleton with constant bone offsets, local
// joint quaternions continuous in time, root position and orientation. Also the forward-kinematics
// check of the solve (how far FK of the solved skeleton lands from the marker-derived joint centres).
//
// Offsets: each joint's offset is the per-axis median, over the capture, of the vector from its
// parent's centre to its centre expressed in the parent's segment frame, so bone lengths are
// constant per capture. Dims: F frames, J = 21 joints.
#pragma once
#include <string>
#include <vector>

#include "motion/body_model.h"
#include "motion/joint_centres.h"
#include "motion/markers.h"
#include "motion/skeleton.h"

namespace choreo::motion {

struct JointError {
  double mean_mm = 0, max_mm = 0;
  int worst_frame = 0;
};

struct SolvedCapture {
  std::string path;
  Motion motion;                     // fps = the capture rate (80)
  JointCentres centres;              // the marker-derived targets
  // Gaps longer than GapFillOptions::max_short_gap, then one report (frames 0..F-1) per marker the
  // capture lacks, saying what stands in for it (substitute_absent_markers).
  std::vector<GapReport> long_gaps;
  std::vector<JointError> fk_error;  // [J] FK vs centres
  int rejected_samples = 0;          // marker samples dropped as glitches (then gap-filled)
};

struct SolveOptions {
  BodyOptions body;
  GapFillOptions gaps;
};

SolvedCapture solve_markers(MarkerData markers, const SolveOptions& opt = {});
// read_c3d + extract_markers + solve_markers. Errors name the file.
SolvedCapture solve_c3d(const std::string& path, const SolveOptions& opt = {});

// FK of `m` against target joint positions [F*J]: per-joint mean and max distance in mm.
std::vector<JointError> fk_errors(const Motion& m, const std::vector<Eigen::Vector3d>& targets);

}  // namespace choreo::motion
