// Readers for the expert choreographies and the CAU list (see choreography.h).
#include "apps/method/choreography.h"

#include <filesystem>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "core/io.h"
#include "core/json_fields.h"
#include "core/json_read.h"
#include "core/text.h"
#include "motion/cau_library.h"
#include "motion/motion_pack.h"

namespace choreo::method {

Vocabulary Vocabulary::from_tags(const std::vector<std::string>& cau_tags) {
  Vocabulary v;
  for (const std::string& t : cau_tags) {
    if (v.ids.count(t)) continue;
    v.ids[t] = static_cast<int>(v.tags.size());
    v.tags.push_back(t);
  }
  for (const char* s : {"SOD", "EOD", "NIL"}) {
    v.ids[s] = static_cast<int>(v.tags.size());
    v.tags.push_back(s);
  }
  return v;
}

int Vocabulary::id_of(const std::string& tag) const {
  auto it = ids.find(tag);
  return it == ids.end() ? nil() : it->second;
}

int ExpertDance::total_beats() const {
  int n = 0;
  for (int b : beats) n += b;
  return n;
}

double ExpertDance::beat_period_s() const {
  const int n = total_beats();
  return n > 0 ? (end_frame - start_frame) / 25.0 / n : 0.0;
}

// Plausibility bounds of a choreography, from the ChoreoNet data (57 dances): start_pos 0..720 and
// end_pos 1036..6325 music frames at 25 fps (dances of 41 s to 4.2 min), 16..119 units of 2..32
// beats, an annotated beat grid of 0.21..0.89 s. Far outside is a typo or corruption, not a dance:
// frames within the first hour of the song, units of 1..kMaxCauBeats beats, a grid of 0.1..2 s
// (600..30 bpm), dance ids 0..99999 (they name music/<type>/<id>.mp3).
constexpr long long kMusicFps = 25, kMaxMusicFrame = 3600 * kMusicFps, kMaxDanceId = 99999;
constexpr double kMinBeatPeriod = 0.1, kMaxBeatPeriod = 2.0;

namespace {

// One dance of `type`.json, every field checked; throws std::invalid_argument("<field> ...").
ExpertDance read_dance(const nlohmann::json& d, const std::string& type) {
  ExpertDance e;
  e.name = json_string(d, "name");
  if (e.name.empty()) throw std::invalid_argument("name is empty");
  e.type = json_string(d, "dance_type");
  if (!type.empty() && e.type != type) throw std::invalid_argument("dance_type is '" + e.type + "' in " + type + ".json");
  e.id = static_cast<int>(json_int(d, "dance_id", 0, kMaxDanceId));
  e.start_frame = static_cast<int>(json_int(d, "start_pos", 0, kMaxMusicFrame - 1));
  e.end_frame = static_cast<int>(json_int(d, "end_pos", 0, kMaxMusicFrame));
  if (e.end_frame <= e.start_frame)
    throw std::invalid_argument("end_pos " + std::to_string(e.end_frame) + " is not after start_pos " + std::to_string(e.start_frame));
  const nlohmann::json& moves = json_field(d, "movements");
  const nlohmann::json& durations = json_field(d, "durations");
  if (!moves.is_array()) throw std::invalid_argument("movements is not an array of CAU tags");
  if (!durations.is_array()) throw std::invalid_argument("durations is not an array of beat counts");
  if (moves.empty()) throw std::invalid_argument("movements is empty (a dance needs at least one unit)");
  if (moves.size() != durations.size())
    throw std::invalid_argument("movements has " + std::to_string(moves.size()) + " units but durations " + std::to_string(durations.size()));
  for (size_t k = 0; k < moves.size(); ++k) {
    const std::string at = "[" + std::to_string(k) + "]";
    std::string tag = json_string_value(moves[k], "movements" + at);
    if (tag != "START" && tag != "HOLD") {
      try {
        motion::check_cau_tag(tag);
      } catch (const std::invalid_argument& ex) {
        throw std::invalid_argument("movements" + at + ": " + ex.what());
      }
    }
    e.movements.push_back(std::move(tag));
    e.beats.push_back(static_cast<int>(json_int_value(durations[k], "durations" + at, 1, motion::kMaxCauBeats)));
  }
  const double period = e.beat_period_s();
  if (!(period >= kMinBeatPeriod && period <= kMaxBeatPeriod)) {
    std::ostringstream os;
    os << "start_pos.." << "end_pos (" << (e.end_frame - e.start_frame) / double(kMusicFps) << " s) over " << e.total_beats()
       << " beats is " << period << " s a beat, outside " << kMinBeatPeriod << ".." << kMaxBeatPeriod << " s (600..30 bpm)";
    throw std::invalid_argument(os.str());
  }
  return e;
}

// How a dance is named in messages: its name if it has a usable one (control characters escaped,
// so the message stays on one line), else its position.
std::string dance_label(const nlohmann::json& d, size_t i) {
  if (d.is_object() && d.contains("name") && d["name"].is_string() && !d["name"].get<std::string>().empty())
    return shown(d["name"].get<std::string>());
  return "dance " + std::to_string(i + 1);
}

}  // namespace

std::vector<ExpertDance> load_expert_dances(const std::string& dir) {
  std::vector<ExpertDance> out;
  for (const char* type : {"C", "R", "T", "W"}) {
    const std::string path = dir + "/choreography/" + type + ".json";
    for (ExpertDance& d : parse_expert_dances(read_file(path), path)) out.push_back(std::move(d));
  }
  if (out.empty()) throw std::runtime_error(dir + "/choreography: the four files hold no dance");
  return out;
}

std::vector<ExpertDance> parse_expert_dances(const std::string& text, const std::string& path) {
  std::vector<ExpertDance> out;
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(path + ": not valid JSON (" + json_error_text(e) + ")");
  }
  if (!j.is_array()) throw std::runtime_error(path + ": expected an array of dances");
  // The style the file holds, from its name (<type>.json); a text of another name is not checked
  // against one.
  std::string type = std::filesystem::path(path).stem().string();
  if (type != "C" && type != "R" && type != "T" && type != "W") type.clear();
  for (size_t i = 0; i < j.size(); ++i) {
    const nlohmann::json& d = j[i];
    try {
      out.push_back(read_dance(d, type));
    } catch (const std::exception& ex) {
      throw std::runtime_error(path + ": " + dance_label(d, i) + "/" + json_error_text(ex));
    }
  }
  return out;
}

std::vector<std::string> load_cau_tags(const std::string& dir, std::map<std::string, int>* beats) {
  const std::string path = dir + "/movement_interval.csv";
  return parse_cau_tags(read_file(path), path, beats);
}

std::vector<std::string> parse_cau_tags(const std::string& text, const std::string& path, std::map<std::string, int>* beats) {
  // The clip library's reader: one parsing rule and one set of bounds for the file.
  std::vector<std::string> tags;
  for (const motion::CauRow& r : motion::parse_movement_intervals(text, path)) {
    tags.push_back(r.tag);
    // The first row with a beat count wins, as in the library (the dataset has a duplicate T-0-0
    // row with none).
    if (beats && r.beats > 0) beats->emplace(r.tag, r.beats);
  }
  return tags;
}

}  // namespace choreo::method
