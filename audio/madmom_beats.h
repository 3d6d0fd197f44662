// madmom's RNN beat activation (Böck, Krebs & Widmer 2015/2016; madmom's RNNBeatProcessor), run on
// choreo's engine from the user's own copy of madmom's published weights (CC BY-NC-SA: never shipped).
//
// Input features, [T][266] at 100 fps ("madmom_beat_input"): for each frame size 1024, 2048, 4096
// with 6 bands per octave each (centred frames, hop 441 at 44.1 kHz, symmetric Hann window scaled
// by 1/32767 as madmom scales it for 16-bit input), |STFT| -> logarithmic filterbank (30 Hz – 17 kHz,
// filters normalised to sum 1, duplicate bins dropped) -> log10(1 + x) -> that spectrogram beside its
// positive difference to the frame diff_frames earlier (diff_frames from the window: 1, 1, 2), the
// first diff_frames differences 0. 2 × (bands of the three resolutions) = 266 values per frame,
// resolutions in ascending frame size.
// Network ("beats_blstm_k", k = 1..8): 3 bidirectional LSTM layers of 25 units with peepholes, then a
// dense sigmoid unit over the 50 outputs. The activation is the mean of the 8 networks.
// The tracker madmom runs after it is DbnBeatTracker with madmom_dbn_options().
#pragma once
#include <string>
#include <vector>

#include "audio/beat_activation.h"
#include "audio/dbn_beats.h"
#include "audio/madmom_manifest.h"
#include "core/tensor.h"

namespace choreo::audio {

// One direction of one LSTM layer in the engine's layout (core/ops.h, lstm); for a plain tanh
// recurrent layer (the onset networks) the same fields hold [H, I], [H, H], [H] and no peephole.
struct LstmWeights {
  Tensor w_ih, w_hh, b_ih, peephole;  // [4H, I], [4H, H], [4H], [3H]
};
// A madmom NeuralNetwork of bidirectional LSTM (or tanh RNN) layers and one dense sigmoid output layer.
struct BlstmNetwork {
  bool lstm = true;                   // false: tanh RNN layers
  std::vector<LstmWeights> fwd, bwd;  // [layers]
  Tensor out_w, out_b;                // [O, 2H], [O]
  // features [T][I] -> [T] (O = 1) network output.
  std::vector<float> run(const std::vector<float>& features, int frames) const;
};

// Loads network `name` (e.g. "beats_blstm_3") from the manifest in `dir` (see madmom_manifest_dir),
// checking every layer's type, activation functions and shapes; throws "<file>: <problem>".
BlstmNetwork load_madmom_blstm(const std::string& dir, const std::string& name);

// [T][266] madmom's beat network input for x [n] mono at sample_rate (44100), T = ceil(n / 441).
std::vector<float> madmom_beat_input(const float* x, size_t n, int sample_rate, int* frames);
// The same layout with log10(log_mul · x + 1) and the difference lag from diff_ratio (the beat
// input is log_mul 1, diff_ratio 0.5; madmom's onset detector uses 5 and 0.25).
std::vector<float> madmom_multires_input(const float* x, size_t n, int sample_rate, float log_mul, double diff_ratio,
                                         int* frames);
constexpr int kMadmomBeatInputs = 266;

// madmom's DBNBeatTrackingProcessor defaults: 55–215 bpm, lambda 100, observation lambda 16, no
// threshold, no tempo prior, no activation floor (the network never outputs exactly 0 or 1).
DbnBeatOptions madmom_dbn_options();

class MadmomBeatActivation : public BeatActivation {
 public:
  // Loads beats_blstm_1 … beats_blstm_8 from `models_dir` (madmom_models or its npy/ folder).
  explicit MadmomBeatActivation(const std::string& models_dir);
  std::string name() const override { return "madmom-blstm"; }
  std::vector<float> compute(SpectrumCache& cache) const override;
  // The ensemble mean on madmom_beat_input features.
  std::vector<float> activation(const std::vector<float>& features, int frames) const;

 private:
  std::vector<BlstmNetwork> nets_;
};

}  // namespace choreo::audio
