// Grid-tempo evaluation (see tempo_eval.h).
#include "audio/tempo_eval.h"

#include <cmath>
#include <set>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "audio/dbn_beats.h"
#include "core/io.h"
#include "core/json_fields.h"

namespace choreo::audio {

std::string GridDance::music_path(const std::string& dir) const { return dir + "/music/" + style + "/" + std::to_string(id) + ".mp3"; }

std::vector<GridDance> read_grid_dances(const std::string& dir) {
  // The same plausibility bounds as the stage-1 reader of these files (apps/method/choreography.cpp):
  // frames within the first hour of music at 25 fps, units of 1..64 beats, ids 0..99999.
  constexpr long long kMaxFrame = 3600 * 25;
  std::vector<GridDance> out;
  for (const char* style : {"C", "R", "T", "W"}) {
    const std::string path = dir + "/choreography/" + style + ".json";
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(read_file(path));
    } catch (const nlohmann::json::exception& e) {
      throw std::runtime_error(path + ": not valid JSON (" + json_error_words(e) + ")");
    }
    if (!j.is_array()) throw std::runtime_error(path + ": expected an array of dances");
    for (size_t i = 0; i < j.size(); ++i) {
      const nlohmann::json& d = j[i];
      try {
        GridDance g;
        g.style = style;
        g.id = static_cast<int>(json_int(d, "dance_id", 0, 99999));
        const long long start = json_int(d, "start_pos", 0, kMaxFrame - 1), end = json_int(d, "end_pos", start + 1, kMaxFrame);
        g.start_s = start / 25.0;
        g.end_s = end / 25.0;
        const nlohmann::json& durations = json_field(d, "durations");
        if (!durations.is_array() || durations.empty()) throw std::invalid_argument("durations is not a list of beat counts");
        for (size_t k = 0; k < durations.size(); ++k)
          g.beats += static_cast<int>(json_int_value(durations[k], "durations[" + std::to_string(k) + "]", 1, 64));
        out.push_back(g);
      } catch (const std::invalid_argument& e) {
        throw std::runtime_error(path + ": dance " + std::to_string(i + 1) + "/" + e.what());
      }
    }
  }
  return out;
}

const char* verdict_name(TempoVerdict v) {
  switch (v) {
    case TempoVerdict::match: return "ok";
    case TempoVerdict::double_tempo: return "double";
    case TempoVerdict::half_tempo: return "half";
    case TempoVerdict::other_ratio: return "wrong";
    case TempoVerdict::no_beats: return "no beats";
  }
  return "?";
}

double tempo_in_span(const std::vector<double>& beats, double start_s, double end_s) {
  std::vector<double> inside;
  for (double b : beats)
    if (b >= start_s && b <= end_s) inside.push_back(b);
  return tempo_from_beats(inside);
}

TempoVerdict classify_tempo(double tracked, double grid, double tol) {
  if (!(tracked > 0)) return TempoVerdict::no_beats;
  auto near = [&](double ref) { return std::abs(tracked - ref) <= tol * ref; };
  if (near(grid)) return TempoVerdict::match;
  if (near(2 * grid)) return TempoVerdict::double_tempo;
  if (near(0.5 * grid)) return TempoVerdict::half_tempo;
  return TempoVerdict::other_ratio;
}

bool grid_contradicts_pulse(const std::string& style, int id) {
  static const std::set<std::pair<std::string, int>> songs = {{"C", 1}, {"C", 4}, {"C", 7}, {"C", 8},
                                                              {"T", 5}, {"W", 16}, {"W", 18}, {"R", 7}};
  return songs.count({style, id}) > 0;
}

}  // namespace choreo::audio
