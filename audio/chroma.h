// Chroma: 12 pitch-class energies per frame at 10 fps, bin 0 = C, 1 = C#, ..., 11 = B.
//
// Pipeline: 44.1 kHz mono -> decimate by 4 (11.025 kHz; FIR passes 0-2.2 kHz) -> |STFT| of
// 8192-sample Hann frames (743 ms, 1.35 Hz bins: semitones apart from 65 Hz up) at 10 fps, centred -> semitone log filterbank
// (12 bands/octave centred on 440 * 2^(k/12) Hz, 65-2100 Hz, filters normalised to unit sum) ->
// log10(1 + 10 a), a = magnitude scaled so a full-scale sine reads 1 -> each band added to its pitch class (round(12 log2(f / 440)) + 9 mod 12) ->
// each frame divided by its maximum (frames with no energy stay 0), so values lie in [0, 1].
#pragma once
#include <vector>

namespace choreo::audio {

struct ChromaOptions {
  int fps = 10;
  int decimation = 4;
  int frame_size = 8192;           // at the decimated rate (743 ms, 1.35 Hz bins)
  double fmin = 65.0, fmax = 2100.0;  // Hz
  float log_mul = 10.f;  // applied to magnitudes scaled so a sine of amplitude A reads A
};

// x: [n] mono at sample_rate -> [frames][12] row-major, frames = ceil(n * fps / sample_rate).
std::vector<float> chroma(const std::vector<float>& x, int sample_rate, const ChromaOptions& opt = {}, int* frames = nullptr);

// Pitch class (0 = C) of a frequency in Hz, A4 = 440 Hz.
int pitch_class(double hz);

}  // namespace choreo::audio
