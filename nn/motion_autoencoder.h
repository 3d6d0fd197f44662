// MotionAutoencoder — the feature extractor behind stage 2's FID (ChoreoNet §6.2 measures
// transitions by the FID of a motion autoencoder's features, as image FID uses an Inception net).
// An MLP over a short segment of motion flattened to one vector:
//
//   enc  Linear(L·C, hidden) + ReLU, Linear(hidden, code)      -> the code FID is computed on
//   dec  Linear(code, hidden) + ReLU, Linear(hidden, L·C)      -> the reconstruction it is trained by
//
// The segment's layout (what the C channels of a frame are) is the caller's; this module only sees
// [N, L·C]. Dims: N segments, L frames, C channels per frame.
#pragma once
#include <memory>
#include <string>

#include "nn/layers.h"

namespace choreo::nn {

struct MotionAutoencoderOptions {
  int frames = 16;     // L
  int channels = 63;   // C (21 joints × xyz)
  int hidden = 256;
  int code = 32;
  int inputs() const { return frames * channels; }
  void validate() const;
  std::string to_json() const;
  static MotionAutoencoderOptions from_json(const std::string& json);
};

class MotionAutoencoder : public Module {
 public:
  MotionAutoencoder(MotionAutoencoderOptions o, Generator& gen);
  Tensor encode(const Tensor& x);            // [N, L·C] -> [N, code]
  Tensor forward(const Tensor& x) override;  // [N, L·C] -> [N, L·C], dec(enc(x))
  MotionAutoencoderOptions options;
  std::shared_ptr<Sequential> enc, dec;
};

}  // namespace choreo::nn
