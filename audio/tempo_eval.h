// Tempo evaluation against the ChoreoNet dataset's annotated beat grids.
//
// A dance's CAUs tile its music beat by beat from `start_pos` to `end_pos` (music frames at 25 fps),
// so its grid tempo is 60 * sum(durations) / ((end_pos - start_pos) / 25) bpm. The grid's phase is
// only approximate, so only the tempo is compared: the tracked tempo (60 / median inter-beat interval
// of the tracked beats inside the dance's span) matches if within `tolerance` (4 %) of the grid
// tempo; else it is a double (or half) error if it matches 2x (0.5x) the grid tempo; else wrong.
#pragma once
#include <string>
#include <vector>

namespace choreo::audio {

struct GridDance {
  std::string style;  // C, R, T, W
  int id = 0;
  double start_s = 0, end_s = 0;  // span of the annotated choreography
  int beats = 0;                  // sum of CAU durations
  double bpm() const { return end_s > start_s ? 60.0 * beats / (end_s - start_s) : 0.0; }
  std::string music_path(const std::string& dataset_dir) const;  // dataset/music/<style>/<id>.mp3
};

// Reads dataset_dir/choreography/{C,R,T,W}.json. Throws naming the file on malformed JSON.
std::vector<GridDance> read_grid_dances(const std::string& dataset_dir);

enum class TempoVerdict { match, double_tempo, half_tempo, other_ratio, no_beats };
const char* verdict_name(TempoVerdict v);

// Tempo of the beats inside [start_s, end_s] (0 with fewer than 2 beats there).
double tempo_in_span(const std::vector<double>& beats, double start_s, double end_s);
TempoVerdict classify_tempo(double tracked_bpm, double grid_bpm, double tolerance = 0.04);

// The songs whose annotated grid contradicts the music's one steady pulse (C/1, C/4, C/7, C/8,
// T/5, W/16, W/18, R/7: the evidence is in docs/audio.md). No tracker can match both, so they do
// not count for the metrical level.
bool grid_contradicts_pulse(const std::string& style, int id);

}  // namespace choreo::audio
