// madmom's deep chroma extractor on the engine (see madmom_chroma.h).
#include "audio/madmom_chroma.h"

#include <stdexcept>

#include "audio/filterbank.h"
#include "audio/madmom_manifest.h"
#include "audio/stft.h"
#include "core/autograd.h"
#include "core/ops.h"

namespace choreo::audio {
using nlohmann::json;

std::vector<float> madmom_chroma_input(const float* x, size_t n, int sample_rate, int* frames_out) {
  constexpr int kFps = 10, kFrameSize = 8192;
  const int T = num_frames(n, sample_rate, kFps);
  FilterbankOptions fo;
  fo.bands_per_octave = 24;
  fo.fmin = 65.0;
  fo.fmax = 2100.0;
  fo.normalise = true;
  const LogFilterbank fb(kFrameSize / 2, double(sample_rate) / kFrameSize, fo);
  if (fb.bands() != kDeepChromaBands)
    throw std::logic_error("madmom_chroma_input: " + std::to_string(fb.bands()) + " bands, the network takes " +
                           std::to_string(kDeepChromaBands));
  // madmom windows 16-bit samples v with hann / 32767; choreo's samples are v / 32768.
  const float scale = 32768.f / 32767.f;
  std::vector<float> spec(size_t(T) * kDeepChromaBands, 0.f);  // [T10][B]; skipped all-zero frames stay 0
  for_each_stft_frame(x, n, sample_rate, kFrameSize, kFps, [&](int k, const float* mag) {
    fb.apply_frame(mag, &spec[size_t(k) * kDeepChromaBands], true, scale, 1.f);
  });
  constexpr int half = kDeepChromaContext / 2;
  std::vector<float> in(size_t(T) * kDeepChromaContext * kDeepChromaBands, 0.f);  // [T10][C][B]
  for (int t = 0; t < T; ++t)
    for (int c = 0; c < kDeepChromaContext; ++c) {
      const int src = t + c - half;
      if (src < 0 || src >= T) continue;
      std::copy_n(&spec[size_t(src) * kDeepChromaBands], kDeepChromaBands,
                  &in[(size_t(t) * kDeepChromaContext + size_t(c)) * kDeepChromaBands]);
    }
  if (frames_out) *frames_out = T;
  return in;
}

MadmomChroma::MadmomChroma(const std::string& models_dir) {
  const MadmomManifest m = read_madmom_manifest(models_dir);
  const std::string name = "chroma_dnn";
  const json& layers = madmom_network_layers(m, name, 4);
  if (layers.size() != 4) throw std::runtime_error(m.path + ": " + name + " has " + std::to_string(layers.size()) +
                                                   " layers, the deep chroma extractor has 4");
  const index_t sizes[5] = {kDeepChromaContext * kDeepChromaBands, 256, 256, 256, 12};
  for (size_t l = 0; l < 4; ++l) {
    const std::string where = name + ".layers." + std::to_string(l);
    const json& layer = layers[l];
    const char* act = l < 3 ? "relu" : "sigmoid";
    if (layer.value("type", "") != "FeedForwardLayer" || layer.value("activation_fn", "") != act)
      throw std::runtime_error(m.path + ": " + where + " is not a " + act + " FeedForwardLayer");
    const index_t in = sizes[l], out = sizes[l + 1];
    // madmom's [in, out] weights as the engine's [out, in].
    w_.push_back(transpose(load_madmom_array(m, layer["weights"], where + ".weights", Shape{in, out}), 0, 1));
    b_.push_back(load_madmom_array(m, layer["bias"], where + ".bias", Shape{out}));
  }
}

std::vector<float> MadmomChroma::network(const std::vector<float>& input, int frames) const {
  NoGradGuard ng;
  const index_t I = w_[0].size(1);
  if (index_t(input.size()) != index_t(frames) * I)
    throw std::invalid_argument("MadmomChroma: input holds " + std::to_string(input.size()) + " values, need " +
                                std::to_string(frames) + " x " + std::to_string(I));
  Tensor h = Tensor::empty({frames, I});
  std::copy(input.begin(), input.end(), h.data());
  for (size_t l = 0; l < w_.size(); ++l) {
    h = linear(h, w_[l], b_[l]);
    h = l + 1 < w_.size() ? relu(h) : sigmoid(h);
  }
  return std::vector<float>(h.data(), h.data() + size_t(frames) * 12);
}

std::vector<float> MadmomChroma::chroma(const float* x, size_t n, int sample_rate, int* frames_out) const {
  int T = 0;
  const std::vector<float> input = madmom_chroma_input(x, n, sample_rate, &T);
  const std::vector<float> y = network(input, T);
  if (frames_out) *frames_out = T;
  return y;
}

}  // namespace choreo::audio
