// movement_interval.csv, the dataset's list of which capture frames hold each CAU (see
// movement_intervals.h).
#include "motion/movement_intervals.h"

#include <cmath>
#include <cstdlib>
#include <stdexcept>

#include "core/io.h"
#include "motion/motion_pack.h"

namespace choreo::motion {
namespace {

// 80 fps frames in a day: far beyond any capture, and small enough for the clip cutter's int counts.
constexpr double kMaxAnyCaptureFrame = 24 * 3600 * 80;

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : line) {
    if (c == ',') { out.push_back(cur); cur.clear(); }
    else cur += c;
  }
  out.push_back(cur);
  return out;
}

// The file's lines, each without its LF or CRLF ending.
std::vector<std::string> csv_lines(const std::string& text) {
  std::vector<std::string> lines;
  size_t at = 0;
  while (at < text.size()) {
    size_t nl = text.find('\n', at);
    if (nl == std::string::npos) nl = text.size();
    std::string line = text.substr(at, nl - at);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(std::move(line));
    at = nl + 1;
  }
  return lines;
}

double parse_number(const std::string& s, const std::string& where, const char* what) {
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || s.find_first_not_of("0123456789.eE+-") != std::string::npos || end != s.c_str() + s.size() || !std::isfinite(v))
    throw std::runtime_error(where + what + " '" + s + "' is not a number");
  return v;
}

}  // namespace

std::vector<CauRow> read_movement_intervals(const std::string& path) { return parse_movement_intervals(choreo::read_file(path), path); }

std::vector<CauRow> parse_movement_intervals(const std::string& text, const std::string& path) {
  const std::vector<std::string> lines = csv_lines(text);
  if (lines.empty()) throw std::runtime_error(path + ": empty file");
  const auto head = split_csv(lines[0]);
  auto col = [&](const char* name) {
    for (size_t i = 0; i < head.size(); ++i)
      if (head[i] == name) return i;
    throw std::runtime_error(path + ": line 1: missing column '" + std::string(name) + "'");
  };
  const size_t c_file = col("c3d_file"), c_tag = col("movement_tag"), c_start = col("start_frame"), c_end = col("end_frame"), c_beats = col("beats");
  std::vector<CauRow> rows;
  for (size_t i = 1; i < lines.size(); ++i) {
    const int n = static_cast<int>(i) + 1;
    if (lines[i].empty()) continue;
    const std::string where = path + ": line " + std::to_string(n) + ": ";
    const auto f = split_csv(lines[i]);
    if (f.size() != head.size())
      throw std::runtime_error(where + std::to_string(f.size()) + " fields, the header has " + std::to_string(head.size()));
    CauRow r;
    r.line = n;
    r.capture = f[c_file];
    r.tag = f[c_tag];
    if (r.capture.empty() || r.tag.empty()) throw std::runtime_error(where + "empty c3d_file or movement_tag");
    try {  // the pack turns both into file names: refuse what it could not store
      check_cau_tag(r.tag);
      check_pack_name(r.capture, "c3d_file");
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(where + e.what());
    }
    r.start_frame = parse_number(f[c_start], where, "start_frame");
    r.end_frame = parse_number(f[c_end], where, "end_frame");
    if (r.end_frame > kMaxAnyCaptureFrame)
      throw std::runtime_error(where + "end_frame " + f[c_end] + " is beyond any capture (more than " +
                               std::to_string(static_cast<long long>(kMaxAnyCaptureFrame)) + " frames)");
    const std::string range = "frame range " + f[c_start] + ".." + f[c_end];
    if (r.start_frame < 0 || r.end_frame <= r.start_frame + 1) throw std::runtime_error(where + range + " is empty or negative");
    if (r.end_frame > kMaxCaptureFrame) throw std::runtime_error(where + range + " ends beyond the first hour of a capture (frame 288000 at 80 fps)");
    if (r.end_frame - r.start_frame > kMaxCauClipFrames) throw std::runtime_error(where + range + " is longer than 60 s at 80 fps (4800 frames): not one dance move");
    const std::string& b = f[c_beats];
    if (!b.empty()) {
      char* end = nullptr;
      const double v = b.find_first_not_of("0123456789.eE+-") == std::string::npos ? std::strtod(b.c_str(), &end) : 0;
      if (end != b.c_str() + b.size() || !(v >= 1 && v <= kMaxCauBeats) || v != std::floor(v))
        throw std::runtime_error(where + "beats '" + b + "' is not a positive integer (a whole number of beats in 1.." + std::to_string(kMaxCauBeats) + ")");
      r.beats = static_cast<int>(v);
    }
    rows.push_back(r);
  }
  if (rows.empty()) throw std::runtime_error(path + ": no rows");
  return rows;
}

}  // namespace choreo::motion
