// The CAU clip library: see cau_library.h.
#include "motion/cau_library.h"

#include <cmath>
#include <filesystem>
#include <set>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "core/io.h"
#include "core/json_fields.h"
#include "motion/kinematic_beats.h"
#include "motion/motion_pack.h"
#include "motion/solver.h"
#include "motion/time_warp.h"

namespace choreo::motion {
namespace fs = std::filesystem;
namespace {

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

std::vector<CauRow> read_movement_intervals(const std::string& path) {
  const std::vector<std::string> lines = csv_lines(choreo::read_file(path));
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
    const std::string range = "frame range " + f[c_start] + ".." + f[c_end];
    if (r.start_frame < 0 || r.end_frame <= r.start_frame + 1) throw std::runtime_error(where + range + " is empty or negative");
    if (r.end_frame > kMaxCaptureFrame) throw std::runtime_error(where + range + " ends beyond the first hour of a capture (frame 288000 at 80 fps)");
    if (r.end_frame - r.start_frame > kMaxCauClipFrames) throw std::runtime_error(where + range + " is longer than 60 s at 80 fps (4800 frames): not one dance move");
    const std::string& b = f[c_beats];
    if (!b.empty()) {
      char* end = nullptr;
      const double v = b.find_first_not_of("0123456789.eE+-") == std::string::npos ? std::strtod(b.c_str(), &end) : 0;
      if (end != b.c_str() + b.size() || !(v >= 1 && v <= kMaxCauBeats) || v != std::floor(v))
        throw std::runtime_error(where + "beats '" + b + "' is not a whole number of beats in 1.." + std::to_string(kMaxCauBeats));
      r.beats = static_cast<int>(v);
    }
    rows.push_back(r);
  }
  if (rows.empty()) throw std::runtime_error(path + ": no rows");
  return rows;
}

std::vector<std::string> read_choreography_tags(const std::string& dir) {
  std::set<std::string> tags;
  if (!fs::is_directory(dir)) throw std::runtime_error(dir + ": not a folder (choreography JSON expected)");
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() != ".json") continue;
    const std::string path = e.path().string();
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(choreo::read_file(path));
    } catch (const nlohmann::json::exception& ex) {
      throw std::runtime_error(path + ": not valid JSON (" + json_error_words(ex) + ")");
    }
    if (!j.is_array()) throw std::runtime_error(path + ": expected an array of dances");
    for (size_t i = 0; i < j.size(); ++i) {
      try {
        const nlohmann::json& moves = json_field(j[i], "movements");
        if (!moves.is_array()) throw std::invalid_argument("movements is not an array of CAU tags");
        for (size_t k = 0; k < moves.size(); ++k) {
          const std::string t = json_string_value(moves[k], "movements[" + std::to_string(k) + "]");
          if (t != "START" && t != "HOLD") check_cau_tag(t);
          tags.insert(t);
        }
      } catch (const std::invalid_argument& ex) {
        const nlohmann::json& d = j[i];
        const bool named = d.is_object() && d.contains("name") && d["name"].is_string() && !d["name"].get<std::string>().empty();
        throw std::runtime_error(path + ": " + (named ? d["name"].get<std::string>() : "dance " + std::to_string(i + 1)) + "/" + ex.what());
      }
    }
  }
  tags.erase("START");
  tags.erase("HOLD");
  return {tags.begin(), tags.end()};
}

CauLibrary build_cau_library(const std::string& data_dir, const LibraryOptions& opt) {
  const std::string csv = data_dir + "/movement_interval.csv";
  const std::vector<CauRow> rows = read_movement_intervals(csv);
  CauLibrary lib;
  std::set<std::string> done;
  std::map<std::string, SolvedCapture> solved;
  for (const CauRow& r : rows) {
    const std::string where = csv + ": line " + std::to_string(r.line) + " (" + r.tag + ")";
    if (done.count(r.tag)) {
      lib.warnings.push_back(where + ": duplicate tag, the first usable row is kept");
      continue;
    }
    if (r.beats == 0) {
      lib.warnings.push_back(where + ": no beat count, row skipped");
      continue;
    }
    const std::string c3d = data_dir + "/raw_c3d/" + r.capture + ".c3d";
    if (!fs::exists(c3d)) {
      if (opt.require_all) throw std::runtime_error(where + ": capture " + c3d + " is missing");
      lib.no_motion.push_back({r.tag, "capture " + r.capture + ".c3d is not in raw_c3d/", r.beats});
      done.insert(r.tag);
      continue;
    }
    auto it = solved.find(r.capture);
    if (it == solved.end()) {
      it = solved.emplace(r.capture, solve_c3d(c3d)).first;
      lib.skeletons[r.capture] = it->second.motion.skeleton;
      for (const auto& g : it->second.long_gaps)
        lib.warnings.push_back(g.filled_by.rfind("absent", 0) == 0 ? c3d + ": marker " + g.marker + " " + g.filled_by
                                                                  : c3d + ": long gap in " + g.marker + " frames " + std::to_string(g.first) + ".." + std::to_string(g.last));
      if (opt.progress) opt.progress("solved " + c3d + " (" + std::to_string(it->second.motion.frames()) + " frames)");
    }
    const Motion& full = it->second.motion;
    if (r.end_frame > full.frames() - 1)
    {
      std::ostringstream os;
      os << where << ": frames " << r.start_frame << ".." << r.end_frame << " lie outside " << c3d << " (" << full.frames() << " frames)";
      throw std::runtime_error(os.str());
    }
    CauClip clip;
    clip.tag = r.tag;
    clip.dance_type = cau_dance_type(r.tag);
    clip.capture = r.capture;
    clip.source_start = r.start_frame;
    clip.source_end = r.end_frame;
    clip.beats = r.beats;
    const int count = static_cast<int>(std::floor(r.end_frame - r.start_frame + 1e-9)) + 1;
    clip.motion = resample_range(full, r.start_frame, count);
    clip.kinematic_beats = kinematic_beats(clip.motion);
    clip.beat_anchors = beat_anchors(clip.kinematic_beats, clip.motion.frames(), clip.beats);
    lib.clips.push_back(std::move(clip));
    done.insert(r.tag);
  }
  const std::string chor = data_dir + "/choreography";
  if (fs::is_directory(chor))
    for (const auto& t : read_choreography_tags(chor))
      if (!done.count(t)) lib.no_motion.push_back({t, "used by a choreography but has no row in movement_interval.csv"});
  if (lib.clips.empty()) throw std::runtime_error(csv + ": no CAU has motion (are the captures in " + data_dir + "/raw_c3d?)");
  return lib;
}

}  // namespace choreo::motion
