// madmom's deep chroma extractor (Korzeniowski & Widmer 2016; madmom's DeepChromaProcessor), run on
// choreo's engine from the user's own copy of madmom's published weights (CC BY-NC-SA: never shipped).
//
// Dims: T10 = ceil(n * 10 / 44100) frames at 10 fps; B = 105 log-filterbank bands; C = 15 context frames.
// Input, [T10][C·B] ("madmom_chroma_input"): centred 8192-sample frames at 10 fps (hop 4410), the
// symmetric Hann window scaled by 1/32767 as madmom scales it for 16-bit input, |STFT| ->
// logarithmic filterbank of 24 bands per octave, 65–2100 Hz, filters normalised to sum 1, duplicate
// bins dropped (105 bands) -> log10(1 + x) -> for each frame the 15 frames centred on it (7 either
// side, zeros beyond the song), concatenated oldest first.
// Network ("chroma_dnn"): dense 1575 -> 256 -> 256 -> 256 with ReLU, then dense 256 -> 12 sigmoid.
// Its output bin 0 is C, 1 = C#, ..., 11 = B (checked on synthetic triads), choreo's own chroma
// order, so it drops into SongFeatures::chroma unchanged.
#pragma once
#include <string>
#include <vector>

#include "core/tensor.h"

namespace choreo::audio {

constexpr int kDeepChromaBands = 105, kDeepChromaContext = 15;

// [T10][1575] the network input for x [n] mono at sample_rate (44100).
std::vector<float> madmom_chroma_input(const float* x, size_t n, int sample_rate, int* frames);

class MadmomChroma {
 public:
  // Loads chroma_dnn from the manifest in `models_dir` (madmom_models or its npy/ folder), checking
  // layer types, activations and shapes; throws "<file>: <problem>".
  explicit MadmomChroma(const std::string& models_dir);
  // x [n] mono at 44.1 kHz -> [T10][12] in [0, 1], bin 0 = C.
  std::vector<float> chroma(const float* x, size_t n, int sample_rate, int* frames) const;
  // The network alone: input [T][1575] -> [T][12].
  std::vector<float> network(const std::vector<float>& input, int frames) const;

 private:
  std::vector<Tensor> w_, b_;  // [layers] weights [out, in], biases [out]
};

}  // namespace choreo::audio
