// madmom's neural onset detector (its OnsetDetector program: Eyben, Böck, Schuller & Graves 2010,
// with tanh units instead of LSTM), run on choreo's engine from the user's copy of madmom's weights.
//
// Input: madmom_multires_input with log10(5x + 1) and diff_ratio 0.25 (differences 1, 2, 3 frames
// back for the 1024, 2048, 4096 frames), [T][266]. Networks "onsets_brnn_1…8": 3 bidirectional tanh
// RNN layers of 25 units and a dense sigmoid unit; the activation is their mean.
// Peak picking as OnsetDetector's defaults: the activation convolved with an (unnormalised) 7-point
// Hamming window (0.07 s), kept where ≥ 0.3 and equal to the maximum of itself and its two
// neighbours, onsets within 30 ms of the previous kept one dropped.
#pragma once
#include <string>
#include <vector>

#include "audio/madmom_beats.h"

namespace choreo::audio {

class MadmomOnsetActivation {
 public:
  explicit MadmomOnsetActivation(const std::string& models_dir);  // loads onsets_brnn_1 … 8
  // x [n] mono at 44.1 kHz -> [T] activation at 100 fps.
  std::vector<float> compute(const float* x, size_t n, int sample_rate) const;

 private:
  std::vector<BlstmNetwork> nets_;
};

// OnsetDetector's peak picking on a 100 fps activation -> onset times (s).
std::vector<double> madmom_onset_peaks(const std::vector<float>& act, double fps = 100.0);

}  // namespace choreo::audio
