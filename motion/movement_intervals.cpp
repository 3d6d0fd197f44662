// movement_interval.csv, the dataset's list of which capture frames hold each CAU (see
// movement_intervals.h).
#include "motion/movement_intervals.h"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "motion/motion_pack.h"

namespace choreo::motion {
namespace {

// 80 fps frames in a day: far beyond any capture, and small enough for the clip cutter's int counts.
constexpr double kMaxCaptureFrame = 24 * 3600 * 80;

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : line) {
    if (c == ',') { out.push_back(cur); cur.clear(); }
    else if (c != '\r') cur += c;
  }
  out.push_back(cur);
  return out;
}

double parse_number(const std::string& s, const std::string& path, int line, const char* what) {
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size() || !std::isfinite(v))
    throw std::runtime_error(path + ": line " + std::to_string(line) + ": " + what + " '" + s + "' is not a number");
  return v;
}

}  // namespace

std::vector<CauRow> read_movement_intervals(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw std::runtime_error(path + ": cannot open file");
  std::ostringstream text;
  text << file.rdbuf();
  return parse_movement_intervals(text.str(), path);
}

std::vector<CauRow> parse_movement_intervals(const std::string& text, const std::string& path) {
  std::istringstream in(text);
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error(path + ": empty file");
  const auto head = split_csv(line);
  auto col = [&](const char* name) {
    for (size_t i = 0; i < head.size(); ++i)
      if (head[i] == name) return static_cast<int>(i);
    throw std::runtime_error(path + ": line 1: missing column '" + std::string(name) + "'");
  };
  const int c_file = col("c3d_file"), c_tag = col("movement_tag"), c_start = col("start_frame"), c_end = col("end_frame"), c_beats = col("beats");
  std::vector<CauRow> rows;
  int n = 1;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty() || line == "\r") continue;
    const auto f = split_csv(line);
    if (f.size() != head.size())
      throw std::runtime_error(path + ": line " + std::to_string(n) + ": " + std::to_string(f.size()) + " fields, the header has " + std::to_string(head.size()));
    CauRow r;
    r.line = n;
    r.capture = f[static_cast<size_t>(c_file)];
    r.tag = f[static_cast<size_t>(c_tag)];
    if (r.capture.empty() || r.tag.empty()) throw std::runtime_error(path + ": line " + std::to_string(n) + ": empty c3d_file or movement_tag");
    try {  // the pack turns both into file names: refuse what it could not store
      check_cau_tag(r.tag);
      check_pack_name(r.capture, "c3d_file");
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(path + ": line " + std::to_string(n) + ": " + e.what());
    }
    r.start_frame = parse_number(f[static_cast<size_t>(c_start)], path, n, "start_frame");
    r.end_frame = parse_number(f[static_cast<size_t>(c_end)], path, n, "end_frame");
    if (r.end_frame > kMaxCaptureFrame)
      throw std::runtime_error(path + ": line " + std::to_string(n) + ": end_frame " + f[static_cast<size_t>(c_end)] +
                               " is beyond any capture (more than " + std::to_string(kMaxCaptureFrame) + " frames)");
    if (r.start_frame < 0 || r.end_frame <= r.start_frame + 1)
      throw std::runtime_error(path + ": line " + std::to_string(n) + ": frame range " + f[static_cast<size_t>(c_start)] + ".." + f[static_cast<size_t>(c_end)] + " is empty or negative");
    const std::string& b = f[static_cast<size_t>(c_beats)];
    if (!b.empty()) {
      const double v = parse_number(b, path, n, "beats");
      if (v < 1 || v > 256 || v != std::floor(v)) throw std::runtime_error(path + ": line " + std::to_string(n) + ": beats '" + b + "' is not a positive integer");
      r.beats = static_cast<int>(v);
    }
    rows.push_back(r);
  }
  if (rows.empty()) throw std::runtime_error(path + ": no rows");
  return rows;
}

}  // namespace choreo::motion
