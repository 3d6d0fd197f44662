// madmom-style logarithmic triangular filterbanks and log compression.
//
// Centre frequencies are fref * 2^(k/B) Hz (B bands per octave, fref = 440 Hz) for all k with
// fmin <= f <= fmax; each is snapped to its nearest FFT bin and duplicate bins are dropped (so low
// bands merge instead of repeating). Consecutive bin triples (start, centre, stop) give a triangle
// rising from 0 at `start` to 1 at `centre` and falling to just above 0 before `stop`; a filter
// narrower than 2 bins becomes a single bin. With `normalise`, each filter sums to 1.
#pragma once
#include <vector>

#include "audio/stft.h"

namespace choreo::audio {

struct FilterbankOptions {
  int bands_per_octave = 12;
  double fmin = 30.0, fmax = 17000.0;  // Hz
  double fref = 440.0;                 // Hz
  bool normalise = false;              // filters sum to 1 (madmom norm_filters)
};

class LogFilterbank {
 public:
  // bins: spectrogram bins (frame_size/2); bin_hz: Hz per bin.
  LogFilterbank(int bins, double bin_hz, const FilterbankOptions& opt);
  int bands() const { return int(start_.size()); }
  double centre_hz(int band) const { return centre_hz_[size_t(band)]; }
  // spec [frames][bins] -> [frames][bands], optionally log10(mul * x + add) compressed.
  Spectrogram apply(const Spectrogram& spec, bool log_compress = true, float mul = 1.f, float add = 1.f) const;
  // One frame: mag [bins] -> out [bands] (what apply does to each row).
  void apply_frame(const float* mag, float* out, bool log_compress = true, float mul = 1.f, float add = 1.f) const;

 private:
  int bins_;
  std::vector<int> start_;                   // [bands] first bin of each filter
  std::vector<std::vector<float>> weights_;  // [bands][width]
  std::vector<double> centre_hz_;            // [bands]
};

}  // namespace choreo::audio
