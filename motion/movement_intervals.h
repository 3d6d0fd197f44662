// movement_interval.csv: one row per CAU clip with its capture (c3d_file), movement_tag,
// start_frame/end_frame (80 fps capture frames) and beats; other columns are ignored. The header
// row names the columns, in any order. cau_library.h builds the clip library from these rows.
#pragma once
#include <string>
#include <vector>

namespace choreo::motion {

struct CauRow {
  int line = 0;  // 1-based line in the csv
  std::string capture, tag;
  double start_frame = 0, end_frame = 0;
  int beats = 0;  // 0 if the csv leaves it empty
};
// Throws "<path>: line N: problem" on a malformed file.
std::vector<CauRow> read_movement_intervals(const std::string& path);
// The same for the file's text; `path` names it in the errors.
std::vector<CauRow> parse_movement_intervals(const std::string& text, const std::string& path);

}  // namespace choreo::motion
