// Global tempo estimate from the activation's autocorrelation (see tempo_estimate.h).
#include "audio/tempo_estimate.h"

#include <cmath>

namespace choreo::audio {

double estimate_global_tempo(const std::vector<float>& act, const GlobalTempoOptions& opt) {
  const long T = long(act.size());
  const int lo = int(std::round(60.0 * opt.fps / opt.max_bpm)), hi = int(std::round(60.0 * opt.fps / opt.min_bpm));
  if (lo < 2 || hi <= lo || T <= hi) return 0.0;
  std::vector<double> acf(size_t(hi) + 1, 0.0);  // [lag] mean of act[t] * act[t + lag]
  for (int L = lo / 2; L <= hi; ++L) {
    double s = 0.0;
    for (long t = 0; t + L < T; ++t) s += double(act[size_t(t)]) * act[size_t(t + L)];
    acf[size_t(L)] = s / double(T - L);
  }
  double best = 0.0;
  int best_lag = 0;
  for (int L = lo; L <= hi; ++L) {
    const double half = L % 2 ? 0.5 * (acf[size_t(L / 2)] + acf[size_t(L / 2 + 1)]) : acf[size_t(L / 2)];
    const double z = std::log2(60.0 * opt.fps / L / opt.centre_bpm) / opt.octaves;
    const double score = (acf[size_t(L)] + opt.half_weight * half) * std::exp(-0.5 * z * z);
    if (score > best) {  // ties keep the shorter period (ascending L): deterministic
      best = score;
      best_lag = L;
    }
  }
  return best_lag ? 60.0 * opt.fps / best_lag : 0.0;
}

}  // namespace choreo::audio
