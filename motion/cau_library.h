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

#include "motion/skeleton.h"

namespace choreo::motion {

// Plausibility bounds of a movement_interval.csv row, from the ChoreoNet data (164 CAUs): beat
// counts are 1..32 (the choreographies' durations 2..32), clips 50..1368 frames (0.6..17 s at
// 80 fps), the last frame used 7003 (88 s into a capture). Anything far outside is a typo or a
// corrupt file, not a dance move: at most 64 beats, a clip of at most 60 s and frames within the
// first hour of a capture (80 fps).
constexpr int kMaxCauBeats = 64;
constexpr double kMaxCauClipFrames = 60 * 80.0;
constexpr double kMaxCaptureFrame = 3600 * 80.0;

struct CauRow {
  int line = 0;  // 1-based line in the csv
  std::string capture, tag;
  double start_frame = 0, end_frame = 0;
  int beats = 0;  // 0 if the csv leaves it empty
};
// The csv's one parsing rule (shared by the clip library and the stage-1 vocabulary): lines end
// with LF or CRLF; fields are split at every ',' (no quoting: tags and capture names cannot hold
// one); a blank line is skipped; the header names the columns, in any order. Every row is checked:
// the tag and capture name (check_cau_tag, check_pack_name), the frame range and the beat count
// (an empty count is allowed: the dataset has a duplicate row without one) against the bounds
// above. Throws "<path>: line N: problem" on a malformed file.
std::vector<CauRow> read_movement_intervals(const std::string& path);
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
