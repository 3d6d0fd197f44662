// KissFFT-based STFT magnitudes (see stft.h).
#include "audio/stft.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include <kiss_fftr.h>

namespace choreo::audio {

int num_frames(size_t n, int sample_rate, int fps) {
  const unsigned long long num = (unsigned long long)n * (unsigned long long)fps;
  return int((num + (unsigned long long)sample_rate - 1) / (unsigned long long)sample_rate);
}

Spectrogram stft_magnitude(const float* x, size_t n, int sample_rate, int frame_size, int fps) {
  if (frame_size < 2 || frame_size % 2) throw std::invalid_argument("stft: frame size must be even, got " + std::to_string(frame_size));
  if (fps <= 0 || sample_rate <= 0) throw std::invalid_argument("stft: fps and sample rate must be positive");
  Spectrogram s;
  s.frames = num_frames(n, sample_rate, fps);
  s.bins = frame_size / 2;
  s.fps = fps;
  s.bin_hz = double(sample_rate) / frame_size;
  s.data.assign(size_t(s.frames) * size_t(s.bins), 0.f);
  if (s.frames == 0) return s;

  std::vector<float> window(static_cast<size_t>(frame_size));  // symmetric Hann, like numpy.hanning
  for (int i = 0; i < frame_size; ++i) window[size_t(i)] = float(0.5 - 0.5 * std::cos(2.0 * M_PI * i / (frame_size - 1)));
  kiss_fftr_cfg cfg = kiss_fftr_alloc(frame_size, 0, nullptr, nullptr);
  if (!cfg) throw std::runtime_error("stft: cannot allocate an FFT of size " + std::to_string(frame_size));
  std::vector<float> frame(static_cast<size_t>(frame_size));                 // [frame_size] windowed samples
  std::vector<kiss_fft_cpx> spec(static_cast<size_t>(frame_size / 2 + 1));   // [frame_size/2 + 1] complex bins
  const long long half = frame_size / 2;
  for (int k = 0; k < s.frames; ++k) {
    const long long centre = (long long)((unsigned long long)k * (unsigned long long)sample_rate / (unsigned long long)fps);
    const long long start = centre - half;
    bool all_zero = true;
    for (int i = 0; i < frame_size; ++i) {
      const long long idx = start + i;
      const float v = (idx >= 0 && idx < (long long)n) ? x[idx] : 0.f;
      all_zero = all_zero && v == 0.f;
      frame[size_t(i)] = v * window[size_t(i)];
    }
    if (all_zero) continue;  // row stays zero
    kiss_fftr(cfg, frame.data(), spec.data());
    float* out = s.row(k);
    for (int b = 0; b < s.bins; ++b) out[b] = std::sqrt(spec[size_t(b)].r * spec[size_t(b)].r + spec[size_t(b)].i * spec[size_t(b)].i);
  }
  kiss_fftr_free(cfg);
  return s;
}

const Spectrogram& SpectrumCache::get(int frame_size) {
  auto it = cache_.find(frame_size);
  if (it != cache_.end()) return *it->second;
  auto s = std::make_unique<Spectrogram>(stft_magnitude(x_, n_, sr_, frame_size, fps_));
  return *(cache_[frame_size] = std::move(s));
}

}  // namespace choreo::audio
