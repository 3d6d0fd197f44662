// Chroma: 12 pitch-class energies per frame at 10 fps, bin 0 = C, 1 = C#, ..., 11 = B.
//
// Pipeline: 44.1 kHz mono -> decimate by 4 (11.025 kHz; FIR passes 0-2.2 kHz) -> |STFT| of
// 4096-sample Hann frames (372 ms, 2.7 Hz bins) at 10 fps, centred -> semitone log filterbank
// (12 bands/octave centred on 440 * 2^(k/12) Hz, 65-2100 Hz, filters normalised to unit sum) ->
// log10(1 + 100 x) -> each band added to its pitch class (round(12 log2(f / 440)) + 9 mod 12) ->
// each frame divided by its maximum (frames with no energy stay 0), so values lie in [0, 1].
#pragma once
#include <vector>

namespace choreo::audio {

struct ChromaOptions {
  int fps = 10;
  int decimation = 4;
  int frame_size = 4096;           // at the decimated rate
  double fmin = 65.0, fmax = 2100.0;  // Hz
  float log_mul = 100.f;
};

// x: [n] mono at sample_rate -> [frames][12] row-major, frames = ceil(n * fps / sample_rate).
std::vector<float> chroma(const std::vector<float>& x, int sample_rate, const ChromaOptions& opt = {}, int* frames = nullptr);

// Pitch class (0 = C) of a frequency in Hz, A4 = 440 Hz.
int pitch_class(double hz);

}  // namespace choreo::audio
