// Onsets: the SuperFlux onset activation (Böck & Widmer, "Maximum filter vibrato suppression for
// onset detection", DAFx 2013) and madmom-style peak picking.
//
// Activation at `fps` (100): |STFT| of 2048-sample Hann frames -> logarithmic filterbank of 24
// bands/octave over 30-17000 Hz (unnormalised triangles) -> log10(1 + x) -> for every band, the
// value minus the maximum over 3 neighbouring bands of the frame `diff_frames` (2) back -> positive
// part summed over bands. The first diff_frames values are 0.
//
// Peak picking (madmom OnsetPeakPickingProcessor, offline): frame t is an onset if
//   act[t] == max(act[t-pre_max .. t+post_max]) and act[t] >= mean(act[t-pre_avg .. t+post_avg]) + threshold
// (windows in frames, clipped at the ends, zeros outside), then onsets closer than `combine` seconds
// to the previous kept onset are dropped.
#pragma once
#include <vector>

#include "audio/stft.h"

namespace choreo::audio {

struct SuperFluxOptions {
  int frame_size = 2048;
  int bands_per_octave = 24;
  double fmin = 30.0, fmax = 17000.0;  // Hz
  int max_bins = 3;                    // width of the frequency maximum filter (bands)
  int diff_frames = 2;                 // difference to this many frames back
};

struct PeakPickOptions {
  double threshold = 1.1;   // activation units above the moving average
  double pre_max = 0.01, post_max = 0.05;  // s
  double pre_avg = 0.15, post_avg = 0.0;   // s
  double combine = 0.03;                   // s: drop onsets this close to the previous one
};

// Announces the spectrogram superflux_activation will read (so it can share an STFT pass).
void want_superflux(SpectrumCache& cache, const SuperFluxOptions& opt = {});
// [frames] SuperFlux activation at cache.fps().
std::vector<float> superflux_activation(SpectrumCache& cache, const SuperFluxOptions& opt = {});

// Peak-picks an activation at `fps`; returns onset times in seconds, ascending.
std::vector<double> pick_onsets(const std::vector<float>& act, double fps, const PeakPickOptions& opt = {});

}  // namespace choreo::audio
