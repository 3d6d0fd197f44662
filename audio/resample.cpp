// Polyphase windowed-sinc resampler (see resample.h).
#include "audio/resample.h"

#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

#include "audio/kaiser.h"

namespace choreo::audio {

Resampler::Resampler(int in_rate, int out_rate, const ResamplerOptions& opt) : in_rate_(in_rate), out_rate_(out_rate) {
  if (in_rate <= 0 || out_rate <= 0) throw std::invalid_argument("Resampler: sample rates must be positive");
  const std::int64_t g = std::gcd(std::int64_t(in_rate), std::int64_t(out_rate));
  up_ = out_rate / g;
  down_ = in_rate / g;
  phases_ = std::min<std::int64_t>(up_, opt.max_phases);
  // Cut-off in cycles per input sample: rolloff * (lower Nyquist) / in_rate.
  const double fc = 0.5 * opt.rolloff * std::min(1.0, double(up_) / double(down_));
  const double half_width = opt.zero_crossings / (2.0 * fc);  // input samples
  half_ = int(std::ceil(half_width));
  taps_ = 2 * half_;
  table_.assign(size_t(phases_ * taps_), 0.f);
  for (std::int64_t r = 0; r < phases_; ++r) {
    const double frac = double(r) / double(phases_);  // fractional input time of this phase
    // Tap j multiplies input sample (q - K + 1 + j); its distance from the output time is:
    for (int j = 0; j < taps_; ++j) {
      const double t = frac + (half_ - 1 - j);
      table_[size_t(r * taps_ + j)] = float(windowed_sinc(t, fc, half_width, opt.kaiser_beta));
    }
  }
}

std::vector<float> Resampler::process(const std::vector<float>& x) const {
  const std::int64_t n_in = std::int64_t(x.size());
  const std::int64_t n_out = (n_in * up_ + down_ - 1) / down_;
  // Zero-padded copy so every output can read its full window without bounds checks.
  std::vector<float> padded(size_t(n_in + 2 * taps_), 0.f);  // [K-1 zeros | x | zeros]
  std::copy(x.begin(), x.end(), padded.begin() + (half_ - 1));
  std::vector<float> y(static_cast<size_t>(n_out));
  for (std::int64_t n = 0; n < n_out; ++n) {
    const std::int64_t pos = n * down_;
    const std::int64_t q = pos / up_, r = pos % up_;
    const std::int64_t row = phases_ == up_ ? r : std::min(phases_ - 1, (r * phases_ + up_ / 2) / up_);
    const float* h = &table_[size_t(row * taps_)];
    const float* s = &padded[size_t(q)];  // == x[q - K + 1]
    float acc[8] = {0, 0, 0, 0, 0, 0, 0, 0};  // fixed-order partial sums: vectorises, deterministic
    int j = 0;
    for (; j + 8 <= taps_; j += 8)
      for (int k = 0; k < 8; ++k) acc[k] += h[j + k] * s[j + k];
    for (; j < taps_; ++j) acc[0] += h[j] * s[j];
    y[size_t(n)] = ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7]));
  }
  return y;
}

std::vector<float> resample(const std::vector<float>& x, int in_rate, int out_rate, const ResamplerOptions& opt) {
  if (in_rate == out_rate) return x;
  return Resampler(in_rate, out_rate, opt).process(x);
}

}  // namespace choreo::audio
