// Grid-tempo evaluation (see tempo_eval.h).
#include "audio/tempo_eval.h"

#include <cmath>
#include <fstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "audio/dbn_beats.h"
#include "core/json_read.h"

namespace choreo::audio {

std::string GridDance::music_path(const std::string& dir) const { return dir + "/music/" + style + "/" + std::to_string(id) + ".mp3"; }

std::vector<GridDance> read_grid_dances(const std::string& dir) {
  std::vector<GridDance> out;
  for (const char* style : {"C", "R", "T", "W"}) {
    const std::string path = dir + "/choreography/" + style + ".json";
    std::ifstream in(path);
    if (!in) throw std::runtime_error(path + ": cannot open");
    nlohmann::json j;
    try {
      in >> j;
      for (const auto& d : j) {
        GridDance g;
        g.style = style;
        g.id = static_cast<int>(json_int(d.at("dance_id"), "dance_id", 0, 1 << 30));
        g.start_s = d.at("start_pos").get<double>() / 25.0;
        g.end_s = d.at("end_pos").get<double>() / 25.0;
        for (int b : json_ints(d.at("durations"), "durations", 0, 1 << 20)) g.beats += b;
        out.push_back(g);
      }
    } catch (const nlohmann::json::exception& e) {
      throw std::runtime_error(path + ": " + json_error_text(e));
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(path + ": " + e.what());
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

}  // namespace choreo::audio
