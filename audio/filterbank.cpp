// Logarithmic triangular filterbank (see filterbank.h).
#include "audio/filterbank.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace choreo::audio {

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
  for (int b = 0; b < bands(); ++b) {
    const float* x = mag + start_[size_t(b)];
    const std::vector<float>& w = weights_[size_t(b)];
    float acc = 0.f;
    for (size_t j = 0; j < w.size(); ++j) acc += w[j] * x[j];
    out[b] = log_compress ? std::log10(mul * acc + add) : acc;
  }
}

}  // namespace choreo::audio
