// A song's dominant tempo from its beat activation, before beat tracking: the autocorrelation of the
// whole activation, each beat period also credited with the periodicity of its half (the
// eighth-note subdivision), weighted by a log-normal preference over tempi.
//
//   score(L) = (acf(L) + half_weight * acf(L / 2)) * exp(-0.5 * (log2(bpm(L) / centre_bpm) / octaves)^2)
//   for every beat period L (frames) of min_bpm..max_bpm, acf(L) = mean_t act[t] * act[t + L]
//   (acf(L/2) for odd L is the mean of its two neighbours); the tempo is 60 * fps / argmax L.
//
// Why the half period: in the songs we dance to, beats are subdivided in two, so the beat level
// repeats at L and its eighth notes at L/2; a level at 2/3 or 3/2 of the beat (which plain
// autocorrelation often prefers: the 3-beat bar of a waltz, a syncopated bass) has no periodicity
// at its half. The DBN tracker then uses the estimate as the centre of its tempo prior, so it keeps
// one metrical level through a song instead of switching to the double in busy sections.
#pragma once
#include <vector>

namespace choreo::audio {

struct GlobalTempoOptions {
  double fps = 100.0;
  double min_bpm = 55.0, max_bpm = 215.0;
  double centre_bpm = 100.0;
  double octaves = 1.0;
  double half_weight = 0.5;
};

// act: [T] beat activation -> dominant tempo in bpm (0 if the activation is silent).
double estimate_global_tempo(const std::vector<float>& act, const GlobalTempoOptions& opt = {});

}  // namespace choreo::audio
