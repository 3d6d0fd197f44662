// movement_interval.csv: one row per CAU clip with its capture (c3d_file), movement_tag,
// start_frame/end_frame (80 fps capture frames) and beats; other columns are ignored. The header
// row names the columns, in any order. cau_library.h builds the clip library from these rows.
#pragma once
#include <string>
#include <vector>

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
// The same for the file's text; `path` names it in the errors.
std::vector<CauRow> parse_movement_intervals(const std::string& text, const std::string& path);

}  // namespace choreo::motion
