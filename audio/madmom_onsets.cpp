// madmom's neural onset detector (see madmom_onsets.h).
#include "audio/madmom_onsets.h"

#include <cmath>

namespace choreo::audio {

MadmomOnsetActivation::MadmomOnsetActivation(const std::string& models_dir) {
  for (int k = 1; k <= 8; ++k) {
    nets_.push_back(load_madmom_blstm(models_dir, "onsets_brnn_" + std::to_string(k)));
    if (nets_.back().lstm)
      throw std::runtime_error(models_dir + ": onsets_brnn_" + std::to_string(k) + " has LSTM layers, expected tanh RNNs");
  }
}

std::vector<float> MadmomOnsetActivation::compute(const float* x, size_t n, int sample_rate) const {
  int T = 0;
  const std::vector<float> in = madmom_multires_input(x, n, sample_rate, 5.f, 0.25, &T);
  std::vector<float> sum(size_t(T), 0.f);
  for (const BlstmNetwork& net : nets_) {
    const std::vector<float> y = net.run(in, T);
    for (size_t t = 0; t < sum.size(); ++t) sum[t] += y[t];
  }
  for (float& v : sum) v /= float(nets_.size());
  return sum;
}

std::vector<double> madmom_onset_peaks(const std::vector<float>& act, double fps) {
  const long T = long(act.size());
  // 'same'-size convolution with a 7-point Hamming window (symmetric, so no flip needed).
  constexpr int K = 7;
  double w[K];
  for (int k = 0; k < K; ++k) w[k] = 0.54 - 0.46 * std::cos(2 * M_PI * k / (K - 1));
  std::vector<double> s(size_t(T), 0.0);
  for (long t = 0; t < T; ++t)
    for (int k = 0; k < K; ++k) {
      const long i = t + k - K / 2;
      if (i >= 0 && i < T) s[size_t(t)] += w[k] * act[size_t(i)];
    }
  constexpr double threshold = 0.3, combine = 0.03;
  std::vector<double> onsets;
  for (long t = 0; t < T; ++t) {
    const double d = s[size_t(t)] >= threshold ? s[size_t(t)] : 0.0;
    if (d <= 0) continue;
    auto kept = [&](long i) { return i < 0 || i >= T ? 0.0 : (s[size_t(i)] >= threshold ? s[size_t(i)] : 0.0); };
    if (d < kept(t - 1) || d < kept(t + 1)) continue;  // not the maximum of its 3-frame window
    const double time = double(t) / fps;
    if (!onsets.empty() && time - onsets.back() <= combine) continue;
    onsets.push_back(time);
  }
  return onsets;
}

}  // namespace choreo::audio
