// STFT magnitudes and the per-song filterbank cache (see stft.h).
#include "audio/stft.h"

#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>

#include <kiss_fftr.h>

#include "audio/fft.h"
#include "audio/filterbank.h"

namespace choreo::audio {

int num_frames(size_t n, int sample_rate, int fps) {
  const unsigned long long num = (unsigned long long)n * (unsigned long long)fps;
  return int((num + (unsigned long long)sample_rate - 1) / (unsigned long long)sample_rate);
}

void for_each_stft_frame(const float* x, size_t n, int sample_rate, int frame_size, int fps,
                         const std::function<void(int, const float*)>& on_frame) {
  if (frame_size < 2 || frame_size % 2) throw std::invalid_argument("stft: frame size must be even, got " + std::to_string(frame_size));
  if (fps <= 0 || sample_rate <= 0) throw std::invalid_argument("stft: fps and sample rate must be positive");
  const int frames = num_frames(n, sample_rate, fps), bins = frame_size / 2;
  if (frames == 0) return;
  std::vector<float> window(static_cast<size_t>(frame_size));  // symmetric Hann, like numpy.hanning
  for (int i = 0; i < frame_size; ++i) window[size_t(i)] = float(0.5 - 0.5 * std::cos(2.0 * M_PI * i / (frame_size - 1)));
  // Power-of-two sizes (all the pipeline uses) take the split-format FFT (fft.h); others KissFFT.
  const bool pow2 = frame_size >= 8 && (frame_size & (frame_size - 1)) == 0;
  std::unique_ptr<RealFftMagnitude> fast = pow2 ? std::make_unique<RealFftMagnitude>(frame_size) : nullptr;
  kiss_fftr_cfg cfg = pow2 ? nullptr : kiss_fftr_alloc(frame_size, 0, nullptr, nullptr);
  if (!pow2 && !cfg) throw std::runtime_error("stft: cannot allocate an FFT of size " + std::to_string(frame_size));
  std::vector<float> frame(static_cast<size_t>(frame_size));                 // [frame_size] windowed samples
  std::vector<kiss_fft_cpx> spec(static_cast<size_t>(frame_size / 2 + 1));   // [frame_size/2 + 1] complex bins
  std::vector<float> mag(static_cast<size_t>(bins));                          // [bins]
  const long long half = frame_size / 2;
  try {
    for (int k = 0; k < frames; ++k) {
      const long long centre = (long long)((unsigned long long)k * (unsigned long long)sample_rate / (unsigned long long)fps);
      const long long start = centre - half;
      bool all_zero = true;
      if (start >= 0 && start + frame_size <= (long long)n) {  // inside the signal: no bounds checks
        const float* s = x + start;
        int nonzero = 0;  // branch-free, so both loops vectorise
        for (int i = 0; i < frame_size; ++i) nonzero |= s[i] != 0.f;
        all_zero = !nonzero;
        for (int i = 0; i < frame_size; ++i) frame[size_t(i)] = s[i] * window[size_t(i)];
      } else {
        for (int i = 0; i < frame_size; ++i) {
          const long long idx = start + i;
          const float v = (idx >= 0 && idx < (long long)n) ? x[idx] : 0.f;
          all_zero = all_zero && v == 0.f;
          frame[size_t(i)] = v * window[size_t(i)];
        }
      }
      if (all_zero) continue;
      if (fast) {
        (*fast)(frame.data(), mag.data());
      } else {
        kiss_fftr(cfg, frame.data(), spec.data());
        for (int b = 0; b < bins; ++b) mag[size_t(b)] = std::sqrt(spec[size_t(b)].r * spec[size_t(b)].r + spec[size_t(b)].i * spec[size_t(b)].i);
      }
      on_frame(k, mag.data());
    }
  } catch (...) {
    if (cfg) kiss_fftr_free(cfg);
    throw;
  }
  if (cfg) kiss_fftr_free(cfg);
}

Spectrogram stft_magnitude(const float* x, size_t n, int sample_rate, int frame_size, int fps) {
  Spectrogram s;
  s.frames = fps > 0 && sample_rate > 0 ? num_frames(n, sample_rate, fps) : 0;
  s.bins = frame_size / 2;
  s.fps = fps;
  s.bin_hz = sample_rate > 0 && frame_size > 0 ? double(sample_rate) / frame_size : 0.0;
  s.data.assign(size_t(s.frames) * size_t(std::max(0, s.bins)), 0.f);
  for_each_stft_frame(x, n, sample_rate, frame_size, fps, [&](int k, const float* mag) { std::copy(mag, mag + s.bins, s.row(k)); });
  return s;
}

SpectrumCache::SpectrumCache(const float* x, size_t n, int sample_rate, int fps) : x_(x), n_(n), sr_(sample_rate), fps_(fps) {}
SpectrumCache::~SpectrumCache() = default;

SpectrumCache::Key SpectrumCache::key(int frame_size, const FilterbankOptions& fb) {
  return {frame_size, fb.bands_per_octave, fb.fmin, fb.fmax, fb.fref, fb.normalise};
}

void SpectrumCache::want(int frame_size, const FilterbankOptions& fb) {
  const Key k = key(frame_size, fb);
  if (!done_.count(k)) pending_[k] = 0;
}

void SpectrumCache::compute_pending(int frame_size) {
  struct Job {
    Key key;
    LogFilterbank fb;
    Spectrogram* out;
  };
  std::vector<Job> jobs;
  const int frames = num_frames(n_, sr_, fps_), bins = frame_size / 2;
  const double bin_hz = double(sr_) / frame_size;
  for (auto it = pending_.begin(); it != pending_.end();) {
    if (std::get<0>(it->first) != frame_size) {
      ++it;
      continue;
    }
    FilterbankOptions fo;
    std::tie(std::ignore, fo.bands_per_octave, fo.fmin, fo.fmax, fo.fref, fo.normalise) = it->first;
    auto s = std::make_unique<Spectrogram>();
    LogFilterbank fb(bins, bin_hz, fo);
    s->frames = frames;
    s->bins = fb.bands();
    s->fps = fps_;
    // Bands of an all-zero frame are log10(1 + 0) = 0, so zero-filled rows are already right.
    s->data.assign(size_t(frames) * size_t(fb.bands()), 0.f);
    jobs.push_back({it->first, std::move(fb), s.get()});
    done_[it->first] = std::move(s);
    it = pending_.erase(it);
  }
  for_each_stft_frame(x_, n_, sr_, frame_size, fps_, [&](int k, const float* mag) {
    for (Job& j : jobs) j.fb.apply_frame(mag, j.out->row(k), true, 1.f, 1.f);
  });
}

const Spectrogram& SpectrumCache::bands(int frame_size, const FilterbankOptions& fb) {
  const Key k = key(frame_size, fb);
  auto it = done_.find(k);
  if (it != done_.end()) return *it->second;
  pending_[k] = 0;
  compute_pending(frame_size);
  return *done_.at(k);
}

}  // namespace choreo::audio
