// madmom's beat activation on the engine (see madmom_beats.h): the layers' loading, the
// multi-resolution input features and the ensemble.
#include "audio/madmom_beats.h"

#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "audio/filterbank.h"
#include "audio/madmom_manifest.h"
#include "core/autograd.h"
#include "core/ops.h"

namespace choreo::audio {
using nlohmann::json;

namespace {

[[noreturn]] void fail(const std::string& file, const std::string& problem) {
  throw std::runtime_error(file + ": " + problem);
}

// madmom's [in, out] weights as the engine's [out, in].
Tensor transposed(const Tensor& w) { return transpose(w, 0, 1); }

// One madmom LSTMLayer -> the engine's gate-stacked layout (i, f, g, o) = (input_gate, forget_gate,
// cell, output_gate); madmom has one bias per gate, which becomes b_ih (b_hh is left out).
LstmWeights load_lstm_layer(const MadmomManifest& m, const json& layer, const std::string& where, index_t in,
                            index_t H) {
  const std::string& manifest = m.path;
  if (layer.value("type", "") != "LSTMLayer") fail(manifest, where + " is not an LSTMLayer");
  if (layer.value("activation_fn", "") != "tanh") fail(manifest, where + ": activation_fn must be tanh");
  std::vector<Tensor> w, r, b, p;
  for (const char* g : {"input_gate", "forget_gate", "cell", "output_gate"}) {
    const std::string gw = where + "." + g;
    if (!layer.contains(g) || !layer[g].is_object()) fail(manifest, gw + " is missing");
    const json& gate = layer[g];
    const bool cell = std::string(g) == "cell";
    if (gate.value("activation_fn", "") != (cell ? "tanh" : "sigmoid"))
      fail(manifest, gw + ": activation_fn must be " + (cell ? "tanh" : "sigmoid"));
    w.push_back(transposed(load_madmom_array(m, gate["weights"], gw + ".weights", Shape{in, H})));
    r.push_back(transposed(load_madmom_array(m, gate["recurrent_weights"], gw + ".recurrent_weights", Shape{H, H})));
    b.push_back(load_madmom_array(m, gate["bias"], gw + ".bias", Shape{H}));
    if (!cell) {
      if (!gate.contains("peephole_weights") || gate["peephole_weights"].is_null())
        fail(manifest, gw + ": no peephole_weights (the beat networks have them)");
      p.push_back(load_madmom_array(m, gate["peephole_weights"], gw + ".peephole_weights", Shape{H}));
    }
  }
  LstmWeights L;
  L.w_ih = concat(w, 0);
  L.w_hh = concat(r, 0);
  L.b_ih = concat(b, 0);
  L.peephole = concat(p, 0);
  return L;
}

// One madmom RecurrentLayer (tanh units): weights [in, H], recurrent_weights [H, H], bias [H].
LstmWeights load_rnn_layer(const MadmomManifest& m, const json& layer, const std::string& where, index_t in,
                           index_t H) {
  const std::string& manifest = m.path;
  if (layer.value("type", "") != "RecurrentLayer") fail(manifest, where + " is not a RecurrentLayer");
  if (layer.value("activation_fn", "") != "tanh") fail(manifest, where + ": activation_fn must be tanh");
  LstmWeights L;
  L.w_ih = transposed(load_madmom_array(m, layer["weights"], where + ".weights", Shape{in, H}));
  L.w_hh = transposed(load_madmom_array(m, layer["recurrent_weights"], where + ".recurrent_weights", Shape{H, H}));
  L.b_ih = load_madmom_array(m, layer["bias"], where + ".bias", Shape{H});
  return L;
}

// h_t = tanh(W_ih x_t + b + W_hh h_{t−1}) over x [1, T, I], read backwards if `reverse`: the input
// projection is one linear op, the recurrence one linear and one tanh op per step.
Tensor tanh_rnn(const Tensor& x, const LstmWeights& L, bool reverse) {
  const index_t T = x.size(1), H = L.w_hh.size(0);
  Tensor gi = reshape(linear(x, L.w_ih, L.b_ih), {T, H});
  std::vector<Tensor> out(static_cast<size_t>(T));
  Tensor h;
  for (index_t s = 0; s < T; ++s) {
    const index_t t = reverse ? T - 1 - s : s;
    Tensor a = slice(gi, 0, t, t + 1);
    h = choreo::tanh(h.defined() ? add(a, linear(h, L.w_hh, Tensor())) : a);
    out[static_cast<size_t>(t)] = h;
  }
  return reshape(concat(out, 0), {1, T, H});
}

}  // namespace

BlstmNetwork load_madmom_blstm(const std::string& dir, const std::string& name) {
  const MadmomManifest m = read_madmom_manifest(dir);
  const std::string& manifest = m.path;
  const json& layers = madmom_network_layers(m, name, 2);
  BlstmNetwork r;
  index_t in = kMadmomBeatInputs, H = 0;
  for (size_t l = 0; l + 1 < layers.size(); ++l) {
    const std::string where = name + ".layers." + std::to_string(l);
    const json& bl = layers[l];
    if (bl.value("type", "") != "BidirectionalLayer") fail(manifest, where + " is not a BidirectionalLayer");
    // LSTM (the beat networks) or tanh RNN (the onset networks), all layers alike; the hidden size
    // from the cell's (or the layer's) bias.
    const bool lstm_layer = bl.contains("fwd_layer") && bl["fwd_layer"].value("type", "") == "LSTMLayer";
    if (l == 0) r.lstm = lstm_layer;
    else if (lstm_layer != r.lstm) fail(manifest, where + ": mixes LSTM and plain recurrent layers");
    try {
      const json& b = lstm_layer ? bl.at("fwd_layer").at("cell").at("bias") : bl.at("fwd_layer").at("bias");
      H = b.at("shape").at(0).get<index_t>();
    } catch (const json::exception&) {
      fail(manifest, where + ": cannot read the layer's size");
    }
    if (H <= 0 || H > 4096) fail(manifest, where + ": absurd layer size " + std::to_string(H));
    auto load = lstm_layer ? load_lstm_layer : load_rnn_layer;
    r.fwd.push_back(load(m, bl["fwd_layer"], where + ".fwd_layer", in, H));
    r.bwd.push_back(load(m, bl["bwd_layer"], where + ".bwd_layer", in, H));
    in = 2 * H;
  }
  const json& out = layers.back();
  const std::string where = name + ".layers." + std::to_string(layers.size() - 1);
  if (out.value("type", "") != "FeedForwardLayer" || out.value("activation_fn", "") != "sigmoid")
    fail(manifest, where + " is not a sigmoid FeedForwardLayer");
  r.out_w = transposed(load_madmom_array(m, out["weights"], where + ".weights", Shape{in, 1}));
  r.out_b = load_madmom_array(m, out["bias"], where + ".bias", Shape{1});
  return r;
}

std::vector<float> BlstmNetwork::run(const std::vector<float>& features, int frames) const {
  NoGradGuard ng;
  const index_t I = fwd.empty() ? 0 : fwd[0].w_ih.size(1);
  if (index_t(features.size()) != index_t(frames) * I)
    throw std::invalid_argument("BlstmNetwork: features hold " + std::to_string(features.size()) + " values, need " +
                                std::to_string(frames) + " x " + std::to_string(I));
  Tensor h = Tensor::empty({1, frames, I});
  std::copy(features.begin(), features.end(), h.data());
  for (size_t l = 0; l < fwd.size(); ++l) {
    const LstmWeights &f = fwd[l], &b = bwd[l];
    if (lstm) {
      Tensor of = choreo::lstm(h, Tensor(), Tensor(), f.w_ih, f.w_hh, f.b_ih, Tensor(), f.peephole, false);
      Tensor ob = choreo::lstm(h, Tensor(), Tensor(), b.w_ih, b.w_hh, b.b_ih, Tensor(), b.peephole, true);
      h = concat({of, ob}, 2);
    } else {
      h = concat({tanh_rnn(h, f, false), tanh_rnn(h, b, true)}, 2);
    }
  }
  Tensor y = sigmoid(linear(h, out_w, out_b));  // [1, T, 1]
  return std::vector<float>(y.data(), y.data() + frames);
}

std::vector<float> madmom_multires_input(const float* x, size_t n, int sample_rate, float log_mul, double diff_ratio,
                                         int* frames_out) {
  constexpr int kFps = 100;
  const int T = num_frames(n, sample_rate, kFps);
  // madmom windows 16-bit samples v with hann / 32767; choreo's samples are v / 32768.
  const float scale = 32768.f / 32767.f;
  struct Resolution {
    std::vector<float> spec;  // [T][bands] log10(1 + filterbank)
    int bands = 0, diff_frames = 1;
  };
  std::vector<Resolution> res;
  const int frame_sizes[3] = {1024, 2048, 4096}, bands_per_octave[3] = {6, 6, 6};
  for (int k = 0; k < 3; ++k) {
    const int frame_size = frame_sizes[k];
    FilterbankOptions fo;
    fo.bands_per_octave = bands_per_octave[k];
    fo.fmin = 30.0;
    fo.fmax = 17000.0;
    fo.normalise = true;
    const LogFilterbank fb(frame_size / 2, double(sample_rate) / frame_size, fo);
    Resolution r;
    r.bands = fb.bands();
    r.spec.assign(size_t(T) * size_t(r.bands), 0.f);  // skipped (all-zero) frames: log10(1 + 0) = 0
    for_each_stft_frame(x, n, sample_rate, frame_size, kFps, [&](int k, const float* mag) {
      fb.apply_frame(mag, &r.spec[size_t(k) * size_t(r.bands)], true, log_mul * scale, 1.f);
    });
    // madmom's diff_frames: half the window minus the first sample where the window exceeds
    // diff_ratio of its maximum, in hops, rounded, at least 1.
    int first = 0;
    for (int i = 0; i < frame_size; ++i)
      if (0.5 - 0.5 * std::cos(2 * M_PI * i / (frame_size - 1)) > diff_ratio) {
        first = i;
        break;
      }
    const double hop = double(sample_rate) / kFps;
    r.diff_frames = std::max(1, int(std::lround((frame_size / 2 - first) / hop)));
    res.push_back(std::move(r));
  }
  int width = 0;
  for (const Resolution& r : res) width += 2 * r.bands;
  if (width != kMadmomBeatInputs)
    throw std::logic_error("madmom_multires_input: " + std::to_string(width) +
                           " features per frame, madmom's networks take " + std::to_string(kMadmomBeatInputs));
  std::vector<float> out(size_t(T) * size_t(width));
  for (int t = 0; t < T; ++t) {
    float* row = &out[size_t(t) * size_t(width)];
    for (const Resolution& r : res) {
      const float* cur = &r.spec[size_t(t) * size_t(r.bands)];
      const float* prev = t >= r.diff_frames ? &r.spec[size_t(t - r.diff_frames) * size_t(r.bands)] : nullptr;
      for (int b = 0; b < r.bands; ++b) row[b] = cur[b];
      for (int b = 0; b < r.bands; ++b) row[r.bands + b] = prev ? std::max(0.f, cur[b] - prev[b]) : 0.f;
      row += 2 * r.bands;
    }
  }
  if (frames_out) *frames_out = T;
  return out;
}

std::vector<float> madmom_beat_input(const float* x, size_t n, int sample_rate, int* frames) {
  return madmom_multires_input(x, n, sample_rate, 1.f, 0.5, frames);
}

DbnBeatOptions madmom_dbn_options() {
  DbnBeatOptions o;
  o.threshold = 0;
  o.activation_floor = 0;
  o.prior_bpm = 0;
  return o;
}

MadmomBeatActivation::MadmomBeatActivation(const std::string& models_dir) {
  for (int k = 1; k <= 8; ++k) nets_.push_back(load_madmom_blstm(models_dir, "beats_blstm_" + std::to_string(k)));
}

std::vector<float> MadmomBeatActivation::activation(const std::vector<float>& features, int frames) const {
  std::vector<float> sum(size_t(frames), 0.f);
  for (const BlstmNetwork& net : nets_) {
    const std::vector<float> y = net.run(features, frames);
    for (size_t t = 0; t < sum.size(); ++t) sum[t] += y[t];
  }
  for (float& v : sum) v /= float(nets_.size());
  return sum;
}

std::vector<float> MadmomBeatActivation::compute(SpectrumCache& cache) const {
  int T = 0;
  const std::vector<float> in = madmom_beat_input(cache.samples(), cache.size(), cache.sample_rate(), &T);
  return activation(in, T);
}

}  // namespace choreo::audio
