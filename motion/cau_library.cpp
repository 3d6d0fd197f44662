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
