// Beat activations: a per-frame (100 fps) value in [0, 1] saying how much frame t looks like a beat.
// The tracker (dbn_beats.h) only sees this vector, so a learned activation (e.g. madmom's BLSTM
// ensemble run from its published weights) can replace the weight-free default by implementing
// BeatActivation; it receives the song's SpectrumCache and may request any STFT size and filterbank from it.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "audio/stft.h"

namespace choreo::audio {

class BeatActivation {
 public:
  virtual ~BeatActivation() = default;
  virtual std::string name() const = 0;
  // -> [frames] activation at cache.fps(), every value in [0, 1].
  virtual std::vector<float> compute(SpectrumCache& cache) const = 0;
  // Announces (SpectrumCache::want) the spectrograms compute() will read, so that they share STFT
  // passes with the onset activation's; optional.
  virtual void want(SpectrumCache&) const {}
};

// Weight-free: multi-resolution log-filtered spectral flux.
//   For each resolution (frame size, bands/octave): |STFT| -> log filterbank 30-17000 Hz ->
//   log10(1 + x) -> positive difference to the previous frame, summed over bands; the bass bands
//   (< bass_hz) count `bass_weight` times (kick drums and bass notes carry the beat).
//   Resolutions are averaged after dividing each by its mean. Then a moving mean over
//   `detrend_window` s is subtracted (half-wave rectified), the result smoothed over 3 frames, and
//   scaled so its `scale_quantile` value maps to `peak_value` (clipped there). Not saturating at 1
//   matters: the tracker's non-beat states pay log(1 - a), so a = 1 on an off-beat hi-hat would
//   forbid the true beat level.
struct FluxResolution {
  int frame_size;
  int bands_per_octave;
};

struct SpectralFluxBeatOptions {
  std::vector<FluxResolution> resolutions{{1024, 6}, {2048, 12}};
  double fmin = 30.0, fmax = 17000.0;  // Hz
  double bass_hz = 250.0;
  double bass_weight = 4.0;
  double detrend_window = 0.5;    // s
  double scale_quantile = 0.98;   // of the frames' values ...
  double peak_value = 1.0;        // ... maps to this (an onset is likely, not certain, to be a beat)
};

class SpectralFluxBeatActivation : public BeatActivation {
 public:
  explicit SpectralFluxBeatActivation(SpectralFluxBeatOptions opt = {}) : opt_(std::move(opt)) {}
  std::string name() const override { return "spectral-flux"; }
  std::vector<float> compute(SpectrumCache& cache) const override;
  void want(SpectrumCache& cache) const override;

 private:
  SpectralFluxBeatOptions opt_;
};

std::unique_ptr<BeatActivation> default_beat_activation();

}  // namespace choreo::audio
