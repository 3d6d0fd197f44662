// Integer-factor decimation with a short Kaiser-windowed FIR, for analyses that only need low
// frequencies (chroma reads 65-2100 Hz, so 44.1 kHz -> 11.025 kHz loses nothing it uses).
// The filter passes [0, pass_hz] and attenuates by ~80 dB everything that would alias into it:
// content between the new Nyquist and (new rate - pass_hz) may alias above pass_hz, which the
// caller promises not to read. Output sample m = FIR output at input sample m * factor.
#pragma once
#include <vector>

namespace choreo::audio {

// x: [n] at `rate` -> [ceil(n / factor)] at rate / factor.
std::vector<float> decimate(const std::vector<float>& x, int rate, int factor, double pass_hz);

}  // namespace choreo::audio
