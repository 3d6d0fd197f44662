// Logarithmic triangular filterbank (see filterbank.h).
#include "audio/filterbank.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <stdexcept>

#include "audio/fixed_order_dot.h"

namespace choreo::audio {

namespace {

// log10 of x > 0 in plain float arithmetic that the compiler vectorises (libm's log10f is a call
// per band, 6 % of the front-end's time). x = m·2^e with m in [sqrt(1/2), sqrt(2)); ln(1 + z) for
// z = m − 1 is z − z²/2 + z³·P(z), P Cephes's degree-8 fit (relative error below 1e-7 on that
// range); ln x = ln m + e·ln 2, with ln 2 split in two so e·ln 2 adds no rounding. Within 2 ulp of
// log10f. Zero, negative, subnormal and non-finite x go to std::log10.
inline float log10_poly(float x) {
  std::uint32_t bits;
  std::memcpy(&bits, &x, sizeof bits);
  float e = float(int((bits >> 23) & 0xffu) - 126);
  bits = (bits & 0x807fffffu) | 0x3f000000u;  // mantissa in [0.5, 1)
  float m;
  std::memcpy(&m, &bits, sizeof m);
  const bool low = m < 0.707106781186547524f;
  e = low ? e - 1.f : e;
  const float z = low ? m + m - 1.f : m - 1.f;
  const float z2 = z * z;
  float p = 7.0376836292e-2f;
  p = p * z - 1.1514610310e-1f;
  p = p * z + 1.1676998740e-1f;
  p = p * z - 1.2420140846e-1f;
  p = p * z + 1.4249322787e-1f;
  p = p * z - 1.6668057665e-1f;
  p = p * z + 2.0000714765e-1f;
  p = p * z - 2.4999993993e-1f;
  p = p * z + 3.3333331174e-1f;
  float y = p * z * z2;
  y += -2.12194440e-4f * e;
  y += -0.5f * z2;
  const float ln = (z + y) + 0.693359375f * e;
  return ln * 0.434294481903251828f;
}

}  // namespace

LogFilterbank::LogFilterbank(int bins, double bin_hz, const FilterbankOptions& opt) : bins_(bins) {
  const double fmax = std::min(opt.fmax, (bins - 1) * bin_hz);
  const int B = opt.bands_per_octave;
  const int left = int(std::floor(std::log2(opt.fmin / opt.fref) * B));
  const int right = int(std::ceil(std::log2(fmax / opt.fref) * B));
  std::vector<int> centre_bins;
  for (int k = left; k < right; ++k) {
    const double f = opt.fref * std::pow(2.0, double(k) / B);
    if (f < opt.fmin || f > fmax) continue;
    // nearest bin (ties go up, as numpy's searchsorted-based rounding does)
    int b = int(std::ceil(f / bin_hz));
    b = std::clamp(b, 1, bins - 1);
    if (f - (b - 1) * bin_hz < b * bin_hz - f) b -= 1;
    if (centre_bins.empty() || centre_bins.back() != b) centre_bins.push_back(b);
  }
  for (size_t i = 0; i + 2 < centre_bins.size(); ++i) {
    int start = centre_bins[i], centre = centre_bins[i + 1], stop = centre_bins[i + 2];
    if (stop - start < 2) {
      centre = start;
      stop = start + 1;
    }
    std::vector<float> w(static_cast<size_t>(stop - start));
    const int rise = centre - start, fall = stop - centre;
    for (int j = 0; j < rise; ++j) w[size_t(j)] = float(j) / rise;
    for (int j = 0; j < fall; ++j) w[size_t(rise + j)] = 1.f - float(j) / fall;
    if (opt.normalise) {
      double sum = 0;
      for (float v : w) sum += v;
      for (float& v : w) v = float(v / sum);
    }
    start_.push_back(start);
    weights_.push_back(std::move(w));
    centre_hz_.push_back(centre * bin_hz);
  }
  if (start_.empty()) throw std::invalid_argument("LogFilterbank: no bands between fmin and fmax at this resolution");
}

Spectrogram LogFilterbank::apply(const Spectrogram& spec, bool log_compress, float mul, float add) const {
  if (spec.bins != bins_) throw std::invalid_argument("LogFilterbank: spectrogram has a different number of bins");
  Spectrogram out;
  out.frames = spec.frames;
  out.bins = bands();
  out.fps = spec.fps;
  out.bin_hz = 0;
  out.data.assign(size_t(out.frames) * size_t(out.bins), 0.f);
  for (int f = 0; f < spec.frames; ++f) apply_frame(spec.row(f), out.row(f), log_compress, mul, add);
  return out;
}

void LogFilterbank::apply_frame(const float* mag, float* out, bool log_compress, float mul, float add) const {
  const int B = bands();
  for (int b = 0; b < B; ++b) {
    const float* x = mag + start_[size_t(b)];
    const std::vector<float>& w = weights_[size_t(b)];
    const float acc = fixed_order_dot(w.data(), x, w.size());
    out[b] = log_compress ? mul * acc + add : acc;
  }
  if (!log_compress) return;
  bool plain = true;  // every argument a positive normal float, as mul · power + 1 always is
  for (int b = 0; b < B; ++b) plain &= out[b] >= 1.17549435e-38f && out[b] <= 3.40282347e38f;
  if (plain) {
    for (int b = 0; b < B; ++b) out[b] = log10_poly(out[b]);
  } else {
    for (int b = 0; b < B; ++b) out[b] = std::log10(out[b]);
  }
}

}  // namespace choreo::audio
