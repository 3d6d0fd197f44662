// The CAU clip library: reads movement_interval.csv (which capture frames hold each choreographic
// action unit) and the choreography JSON files (every CAU the experts used), solves each capture
// once, cuts each CAU's clip (fractional start frames are resampled by slerp), and finds its
// kinematic beats and beat anchors. CAUs without motion are listed with the reason.
//
// Frames: the csv's start_frame/end_frame are 80 fps capture frames counted from 0 at the first
// stored frame; a clip holds frames start, start+1, ... up to end (inclusive).
#pragma once
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "motion/movement_intervals.h"
#include "motion/skeleton.h"

namespace choreo::motion {

// Every CAU tag used by the choreographies in `dir` (*.json), START/HOLD excluded.
std::vector<std::string> read_choreography_tags(const std::string& dir);

struct CauClip {
  std::string tag, dance_type, capture;
  double source_start = 0, source_end = 0;  // capture frames
  int beats = 0;
  Motion motion;                      // local rotations + root, at the capture rate
  std::vector<double> kinematic_beats;  // clip frames
  std::vector<double> beat_anchors;     // [beats+1] clip frames
};

struct NoMotion {
  std::string tag, reason;
  int beats = 0;  // from the csv when known, else 0
};

struct CauLibrary {
  std::vector<CauClip> clips;
  std::vector<NoMotion> no_motion;
  std::map<std::string, Skeleton> skeletons;  // per capture
  std::vector<std::string> warnings;
};

struct LibraryOptions {
  bool require_all = false;  // a row whose capture is missing is an error instead of "no motion"
  std::function<void(const std::string&)> progress;  // one line per capture solved
};

// data_dir holds movement_interval.csv, raw_c3d/ and choreography/.
CauLibrary build_cau_library(const std::string& data_dir, const LibraryOptions& opt = {});

}  // namespace choreo::motion
