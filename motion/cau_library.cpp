// The CAU clip library: see cau_library.h.
#include "motion/cau_library.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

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
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open file");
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

std::vector<std::string> read_choreography_tags(const std::string& dir) {
  std::set<std::string> tags;
  if (!fs::is_directory(dir)) throw std::runtime_error(dir + ": not a folder (choreography JSON expected)");
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() != ".json") continue;
    std::ifstream in(e.path());
    nlohmann::json j;
    try {
      in >> j;
      for (const auto& d : j)
        for (const auto& t : d.at("movements")) tags.insert(t.get<std::string>());
      for (const auto& t : tags)
        if (t != "START" && t != "HOLD") check_cau_tag(t);
    } catch (const std::invalid_argument& ex) {
      throw std::runtime_error(e.path().string() + ": " + ex.what());
    } catch (const std::exception& ex) {
      throw std::runtime_error(e.path().string() + ": malformed choreography JSON (" + ex.what() + ")");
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
