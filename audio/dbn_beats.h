// Beat tracking with a dynamic Bayesian network over a bar-pointer state space, decoded by Viterbi
// (after madmom's DBNBeatTrackingProcessor; Krebs, Böck & Widmer, ISMIR 2015).
//
// Dims: T frames (100 fps); I tempo intervals (beat periods in frames, every integer from
// round(60*fps/max_bpm) to round(60*fps/min_bpm): 28..109 at 100 fps, 55..215 bpm); S = sum of the
// intervals states (5617), state (i, p) = interval i, position p in 0..i-1 within the beat.
// - Transitions: (i, p) -> (i, p+1) with probability 1 inside a beat; at the beat boundary
//   (i, i-1) -> (j, 0) with probability exp(-lambda * |j/i - 1|), normalised over j, entries below
//   2.2e-16 dropped (so each interval reaches only intervals within about +-36 %).
// - Observations: positions p < i / obs_lambda are "beat" states with likelihood a[t], the others
//   (1 - a[t]) / (obs_lambda - 1), a = the beat activation.
// - Viterbi in double log space (madmom's precision; the observation logs in float, as madmom
//   computes them). Only the beat-boundary states have a choice of predecessor: so the back-pointers
//   are [T][I] bytes, not [T][S], and each frame forms only the I entry scores, every other
//   state's score being an entry plus a sum of observations (prefix sums): O(transitions) per
//   frame instead of O(S).
// - Each run of consecutive beat-state frames on the best path yields one beat, placed at the
//   activation maximum inside the run.
// Frames before the first / after the last activation >= `threshold` are not tracked; an activation
// that never reaches it gives no beats.
#pragma once
#include <vector>

namespace choreo::audio {

struct DbnBeatOptions {
  double fps = 100.0;
  double min_bpm = 55.0, max_bpm = 215.0;
  double transition_lambda = 100.0;
  double observation_lambda = 16.0;
  double threshold = 0.05;  // activation level below which leading/trailing frames are skipped
  bool correct = true;      // snap each beat to the activation peak in its beat-state run
  // Activations are clamped to [floor, 1 - floor] for the observation model: a beat state over an
  // exactly-zero activation then costs log(floor) instead of -inf (a sparse flux activation is 0
  // between onsets, unlike madmom's RNN output).
  double activation_floor = 1e-6;
  // Optional log-normal tempo prior (0 = off, as madmom): every frame spent at tempo b costs
  // prior_weight * 0.5 * (log2(b / prior_bpm) / prior_octaves)^2. It settles the metrical level a
  // weight-free activation leaves ambiguous (onsets on every eighth note make 2x tempo plausible).
  double prior_bpm = 0.0;
  double prior_octaves = 1.0;
  double prior_weight = 1.0;
};

class DbnBeatTracker {
 public:
  explicit DbnBeatTracker(const DbnBeatOptions& opt = {});
  // act: [T] beat activation in [0, 1] -> beat times in seconds, ascending.
  std::vector<double> track(const std::vector<float>& act) const;
  int num_states() const { return num_states_; }
  int num_intervals() const { return int(intervals_.size()); }

 private:
  DbnBeatOptions opt_;
  std::vector<int> intervals_;                // [I] beat periods in frames
  std::vector<int> beat_positions_;           // [I] positions p < this are beat states
  std::vector<double> beat_prior_;            // [I] log prior of one whole beat at interval i
  int num_states_ = 0;
  // Sparse tempo transitions into interval j: from_[j] lists (i, log p(i -> j)).
  std::vector<std::vector<std::pair<int, double>>> from_;
};

// Tempo in bpm from beat times: 60 / the mean of the inter-beat intervals within -20 %..+25 % of
// their median (0 if fewer than 2 beats).
double tempo_from_beats(const std::vector<double>& beats);

}  // namespace choreo::audio
