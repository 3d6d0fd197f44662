// Weight-free multi-resolution spectral-flux beat activation (see beat_activation.h).
#include "audio/beat_activation.h"

#include <algorithm>
#include <cmath>

#include "audio/filterbank.h"

namespace choreo::audio {

namespace {
FilterbankOptions resolution_filterbank(const SpectralFluxBeatOptions& opt, const FluxResolution& r) {
  FilterbankOptions fo;
  fo.bands_per_octave = r.bands_per_octave;
  fo.fmin = opt.fmin;
  fo.fmax = opt.fmax;
  return fo;
}
}  // namespace

void SpectralFluxBeatActivation::want(SpectrumCache& cache) const {
  for (const FluxResolution& r : opt_.resolutions) cache.want(r.frame_size, resolution_filterbank(opt_, r));
}

std::vector<float> SpectralFluxBeatActivation::compute(SpectrumCache& cache) const {
  const int T = num_frames(cache.size(), cache.sample_rate(), cache.fps());
  std::vector<float> sum(size_t(T), 0.f);  // [T] mean-normalised flux summed over resolutions
  for (const FluxResolution& r : opt_.resolutions) {
    const FilterbankOptions fo = resolution_filterbank(opt_, r);
    const Spectrogram& ls = cache.bands(r.frame_size, fo);  // [T][bands]
    const LogFilterbank fb(r.frame_size / 2, double(cache.sample_rate()) / r.frame_size, fo);  // for the band centres
    std::vector<float> weight(static_cast<size_t>(ls.bins));
    for (int b = 0; b < ls.bins; ++b) weight[size_t(b)] = fb.centre_hz(b) < opt_.bass_hz ? float(opt_.bass_weight) : 1.f;
    std::vector<float> flux(size_t(T), 0.f);
    double total = 0.0;
    for (int t = 1; t < T; ++t) {
      const float *cur = ls.row(t), *prev = ls.row(t - 1);
      float s = 0.f;
      for (int b = 0; b < ls.bins; ++b) s += weight[size_t(b)] * std::max(0.f, cur[b] - prev[b]);
      flux[size_t(t)] = s;
      total += s;
    }
    const double mean = total / std::max(1, T);
    if (mean <= 1e-9) continue;  // silence at this resolution
    for (int t = 0; t < T; ++t) sum[size_t(t)] += float(flux[size_t(t)] / mean);
  }
  // Subtract a centred moving mean (rectified): removes slow loudness swells, keeps attacks.
  const int half = std::max(1, int(std::round(opt_.detrend_window * cache.fps() / 2)));
  std::vector<double> prefix(size_t(T) + 1, 0.0);
  for (int t = 0; t < T; ++t) prefix[size_t(t) + 1] = prefix[size_t(t)] + sum[size_t(t)];
  std::vector<float> det(static_cast<size_t>(T));
  for (int t = 0; t < T; ++t) {
    const int a = std::max(0, t - half), b = std::min(T - 1, t + half);
    const double m = (prefix[size_t(b) + 1] - prefix[size_t(a)]) / (b - a + 1);
    det[size_t(t)] = std::max(0.f, float(sum[size_t(t)] - m));
  }
  std::vector<float> act(static_cast<size_t>(T));
  for (int t = 0; t < T; ++t) {  // [1 2 1]/4 smoothing: beat peaks span the tracker's beat states
    const float l = det[size_t(std::max(0, t - 1))], c = det[size_t(t)], r = det[size_t(std::min(T - 1, t + 1))];
    act[size_t(t)] = 0.25f * l + 0.5f * c + 0.25f * r;
  }
  if (T == 0) return act;
  std::vector<float> sorted(act);
  const size_t q = std::min(sorted.size() - 1, size_t(opt_.scale_quantile * double(sorted.size())));
  std::nth_element(sorted.begin(), sorted.begin() + long(q), sorted.end());
  const float scale = sorted[q];
  if (!(scale > 1e-6f)) {
    std::fill(act.begin(), act.end(), 0.f);  // nothing happens in this song
    return act;
  }
  const float peak = float(opt_.peak_value);
  for (float& v : act) v = peak * std::min(1.f, v / scale);
  return act;
}

std::unique_ptr<BeatActivation> default_beat_activation() { return std::make_unique<SpectralFluxBeatActivation>(); }

}  // namespace choreo::audio
