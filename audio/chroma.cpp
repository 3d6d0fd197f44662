// Pitch-class profile from a semitone filterbank (see chroma.h).
#include "audio/chroma.h"

#include <algorithm>
#include <cmath>

#include "audio/decimate.h"
#include "audio/filterbank.h"
#include "audio/stft.h"

namespace choreo::audio {

int pitch_class(double hz) {
  const int semis = int(std::lround(12.0 * std::log2(hz / 440.0)));
  return ((semis + 9) % 12 + 12) % 12;
}

std::vector<float> chroma(const std::vector<float>& x, int sample_rate, const ChromaOptions& opt, int* frames_out) {
  const int T = num_frames(x.size(), sample_rate, opt.fps);
  if (frames_out) *frames_out = T;
  std::vector<float> out(size_t(T) * 12, 0.f);  // [T][12]
  if (T == 0) return out;
  const std::vector<float> low = decimate(x, sample_rate, opt.decimation, opt.fmax * 1.05);
  const int low_rate = sample_rate / opt.decimation;
  FilterbankOptions fo;
  fo.bands_per_octave = 12;
  fo.fmin = opt.fmin;
  fo.fmax = opt.fmax;
  fo.normalise = true;
  const LogFilterbank fb(opt.frame_size / 2, double(low_rate) / opt.frame_size, fo);
  const float to_amplitude = 4.f / float(opt.frame_size);  // Hann: a sine of amplitude A peaks at A * N / 4
  std::vector<int> pc(static_cast<size_t>(fb.bands()));
  for (int b = 0; b < fb.bands(); ++b) pc[size_t(b)] = pitch_class(fb.centre_hz(b));
  const int F = std::min(T, num_frames(low.size(), low_rate, opt.fps));
  // Streamed frame by frame (no full spectrogram kept); all-zero frames keep log10(1 + 0) = 0 bands.
  std::vector<float> bands(size_t(F) * size_t(fb.bands()), 0.f);  // [F][bands]
  for_each_stft_frame(low.data(), low.size(), low_rate, opt.frame_size, opt.fps, [&](int k, const float* mag) {
    if (k < F) fb.apply_frame(mag, &bands[size_t(k) * size_t(fb.bands())], true, opt.log_mul * to_amplitude, 1.f);
  });
  for (int t = 0; t < F; ++t) {
    float* o = &out[size_t(t) * 12];
    const float* r = &bands[size_t(t) * size_t(fb.bands())];
    for (int b = 0; b < fb.bands(); ++b) o[pc[size_t(b)]] += r[b];
    const float mx = *std::max_element(o, o + 12);
    if (mx > 1e-6f)
      for (int c = 0; c < 12; ++c) o[c] /= mx;
    else
      std::fill(o, o + 12, 0.f);
  }
  return out;
}

}  // namespace choreo::audio
