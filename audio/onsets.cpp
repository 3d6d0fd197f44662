// SuperFlux onset activation and peak picking (see onsets.h).
#include "audio/onsets.h"

#include <algorithm>
#include <cmath>

#include "audio/filterbank.h"

namespace choreo::audio {

namespace {
FilterbankOptions superflux_filterbank(const SuperFluxOptions& opt) {
  FilterbankOptions fo;
  fo.bands_per_octave = opt.bands_per_octave;
  fo.fmin = opt.fmin;
  fo.fmax = opt.fmax;
  fo.normalise = false;
  return fo;
}
}  // namespace

void want_superflux(SpectrumCache& cache, const SuperFluxOptions& opt) { cache.want(opt.frame_size, superflux_filterbank(opt)); }

std::vector<float> superflux_activation(SpectrumCache& cache, const SuperFluxOptions& opt) {
  const Spectrogram& logspec = cache.bands(opt.frame_size, superflux_filterbank(opt));  // [frames][bands]
  const int T = logspec.frames, B = logspec.bins, r = opt.max_bins / 2;
  std::vector<float> act(size_t(T), 0.f);
  std::vector<float> maxed(static_cast<size_t>(B));  // [bands] frequency-max-filtered reference frame
  for (int t = opt.diff_frames; t < T; ++t) {
    const float* ref = logspec.row(t - opt.diff_frames);
    for (int b = 0; b < B; ++b) {
      float m = ref[b];
      for (int k = std::max(0, b - r); k <= std::min(B - 1, b + r); ++k) m = std::max(m, ref[k]);
      maxed[size_t(b)] = m;
    }
    const float* cur = logspec.row(t);
    float sum = 0.f;
    for (int b = 0; b < B; ++b) sum += std::max(0.f, cur[b] - maxed[size_t(b)]);
    act[size_t(t)] = sum;
  }
  return act;
}

std::vector<double> pick_onsets(const std::vector<float>& act, double fps, const PeakPickOptions& opt) {
  const int T = int(act.size());
  const int pre_max = int(std::round(opt.pre_max * fps)), post_max = int(std::round(opt.post_max * fps));
  const int pre_avg = int(std::round(opt.pre_avg * fps)), post_avg = int(std::round(opt.post_avg * fps));
  // Prefix sums for the moving average (zeros outside the signal, as scipy's mode='constant').
  std::vector<double> prefix(size_t(T) + 1, 0.0);
  for (int t = 0; t < T; ++t) prefix[size_t(t) + 1] = prefix[size_t(t)] + act[size_t(t)];
  const double avg_len = pre_avg + post_avg + 1;
  std::vector<double> onsets;
  for (int t = 0; t < T; ++t) {
    const float v = act[size_t(t)];
    if (v <= 0.f) continue;
    double mean = 0.0;
    if (avg_len > 1) {
      const int a = std::max(0, t - pre_avg), b = std::min(T - 1, t + post_avg);
      mean = (prefix[size_t(b) + 1] - prefix[size_t(a)]) / avg_len;
    }
    if (v < mean + opt.threshold) continue;
    bool is_max = true;
    for (int k = std::max(0, t - pre_max); k <= std::min(T - 1, t + post_max) && is_max; ++k) is_max = act[size_t(k)] <= v;
    if (!is_max) continue;
    const double time = t / fps;
    if (!onsets.empty() && time - onsets.back() <= opt.combine + 1e-9) continue;
    onsets.push_back(time);
  }
  return onsets;
}

}  // namespace choreo::audio
