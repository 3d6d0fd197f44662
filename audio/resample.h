// Band-limited sample-rate conversion (polyphase windowed sinc), used to bring every decoded file to
// the 44.1 kHz analysis rate.
//
// Design: for a rate change in/out = M/L (reduced), output sample n sits at input time n*M/L. Its
// value is the dot product of the 2K input samples around that time with a Kaiser-windowed sinc whose
// cut-off is `rolloff` times the lower of the two Nyquist frequencies. Each of the L fractional
// phases has its own precomputed row of 2K taps (exact for every standard rate: 48k -> 44.1k has
// L = 147); if L exceeds `max_phases` the phase is rounded to the nearest of max_phases rows
// (time error <= 1/(2*max_phases) of an input sample).
//
// Defaults: 32 zero crossings per side, rolloff 0.9, beta 10.06 (Kaiser, ~100 dB). With these the
// pass band is flat to ~1e-3 dB up to 0.4 * the lower rate and everything above the lower Nyquist is
// attenuated by > 90 dB (tests/audio/test_resample.cpp measures both on stepped sine sweeps).
#pragma once
#include <cstdint>
#include <vector>

namespace choreo::audio {

struct ResamplerOptions {
  int zero_crossings = 32;   // sinc zero crossings on each side of the kernel centre
  double rolloff = 0.90;     // cut-off as a fraction of the lower Nyquist frequency
  double kaiser_beta = 10.06;
  int max_phases = 4096;     // rows of the polyphase table before phases are rounded
};

class Resampler {
 public:
  Resampler(int in_rate, int out_rate, const ResamplerOptions& opt = {});
  // x: [n] samples at in_rate -> [ceil(n * out_rate / in_rate)] samples at out_rate.
  std::vector<float> process(const std::vector<float>& x) const;
  int taps() const { return taps_; }
  std::int64_t phases() const { return phases_; }

 private:
  int in_rate_, out_rate_;
  std::int64_t up_ = 1, down_ = 1;  // L and M: out/in = L/M, reduced
  std::int64_t phases_ = 1;         // rows in table_ (== up_ unless capped)
  int half_ = 0;                    // K: taps on each side
  int taps_ = 0;                    // 2K
  std::vector<float> table_;        // [phases_][taps_]
};

// Convenience: one-shot conversion (identity copy when the rates agree).
std::vector<float> resample(const std::vector<float>& x, int in_rate, int out_rate, const ResamplerOptions& opt = {});

}  // namespace choreo::audio
