// Beat- and onset-tracking evaluation with mir_eval's definitions (mir_eval.beat, mir_eval.onset;
// Davies, Degara & Plumbley 2009, "Evaluation methods for musical audio beat tracking algorithms").
// Times in seconds, ascending. Like mir_eval's metric functions, nothing is trimmed here
// (mir_eval.beat.evaluate first drops beats before 5 s: see trim_before).
#pragma once
#include <string>
#include <vector>

namespace choreo::audio {

// Greedy maximum matching of events within +-window s (each reference and estimate used at most
// once). On a line with a symmetric window, matching in time order is a maximum matching, so the
// count equals mir_eval's bipartite (Hopcroft-Karp) match_events.
int count_matches(const std::vector<double>& ref, const std::vector<double>& est, double window);

struct PRF {
  double precision = 0, recall = 0, f_measure = 0;
};
// F, P, R of matched events; all 0 if either list is empty (as mir_eval).
PRF match_prf(const std::vector<double>& ref, const std::vector<double>& est, double window);

struct BeatScores {
  double f_measure = 0;  // +-70 ms
  double cemgil = 0;     // sigma 40 ms, original metrical level
  double cemgil_best = 0;  // best over the metrical variations
  double p_score = 0;    // McKinney, threshold 0.2 of the median inter-annotation interval
  double cml_c = 0, cml_t = 0, aml_c = 0, aml_t = 0;  // continuity, phase/period threshold 0.175
};

double beat_f_measure(const std::vector<double>& ref, const std::vector<double>& est, double window = 0.07);
// Returns {accuracy at the annotated level, max over the 5 metrical variations}.
std::pair<double, double> cemgil(const std::vector<double>& ref, const std::vector<double>& est, double sigma = 0.04);
double p_score(const std::vector<double>& ref, const std::vector<double>& est, double threshold = 0.2);
// {CMLc, CMLt, AMLc, AMLt}.
std::vector<double> continuity(const std::vector<double>& ref, const std::vector<double>& est, double phase_threshold = 0.175,
                               double period_threshold = 0.175);
// Throws std::invalid_argument unless every time lies in [0, kMaxEventTime] (times_io.h) and the
// times increase.
void check_event_times(const std::vector<double>& times, const std::string& what);
// All metrics; throws (check_event_times) on times out of range or out of order.
BeatScores evaluate_beats(const std::vector<double>& ref, const std::vector<double>& est);

// mir_eval's metrical variations of a reference: original, off-beat, double, half (odd), half (even).
std::vector<std::vector<double>> reference_variations(const std::vector<double>& ref);

std::vector<double> trim_before(const std::vector<double>& t, double min_time);

// Onsets: mir_eval.onset.f_measure, window +-50 ms. Throws as evaluate_beats.
PRF evaluate_onsets(const std::vector<double>& ref, const std::vector<double>& est, double window = 0.05);

}  // namespace choreo::audio
