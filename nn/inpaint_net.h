// InpaintNet — one ChoreoNet spatial-temporal inpainting sub-model (Ye et al. 2020, §5.2, §6.1); the
// joint model (P = 4·(J − 1): a quaternion per non-root joint) and the root model (P = 7: velocity +
// quaternion) are two instances. The "joint" preset keeps P = 96, the torch reference's 24-joint
// value, which the benchmarks and `choreo model-info` use; choreo's own skeleton has 21 joints, so
// the joint net that choreo trains and runs has P = 80 (the stage-2 app sets P from the skeleton).
// Same structure and parameter names as peers/torch_ref/motion_model.py:
//
//   frame_enc  6 × Conv1d(k3, pad 1) over time, P→128→128→128→128→128→84, ReLU after the first 5
//   unet       the [T=192, 84] feature map as a 1-channel image, zero-padded to 192×96 (6 columns
//              each side) so 4 poolings divide evenly; per level i: double_conv (2 × [Conv3×3 pad 1 +
//              ReLU]), keep skip, MaxPool2d(2); bottleneck double_conv at 12×6; per level back up:
//              ConvTranspose2d(2, stride 2), concat [up, skip], double_conv; head Conv2d 1×1 → 1
//              channel; crop back to 84 columns
//   frame_dec  6 × Conv1d(k3, pad 1), 84→128→…→128→P, ReLU after the first 5
//
// U-Net channel plans: "flat32" (32 at every level and the bottleneck — the paper's "32 hidden
// channels" read literally, choreo's default) or "32-64-128-256" (bottleneck 256; the torch
// reference's default).
// Dims: N batch, T frames, P parameters per frame, F = 84 features, Fp = 96 padded.
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "nn/layers.h"

namespace choreo::nn {

struct InpaintNetOptions {
  int params = 96;                       // P
  int frames = 192;                      // T (must be divisible by 2^levels)
  int feat = 84, feat_pad = 96;          // F and the padded width Fp (divisible by 2^levels)
  int hidden = 128;                      // frame encoder/decoder hidden channels
  int frame_layers = 6;                  // Conv1d layers in each of frame_enc / frame_dec; 0: none
                                         // (Table 3's ablation: the U-Net sees [T, P], feat = P)
  int kernel = 3;                        // frame conv kernel (odd; padding kernel/2)
  std::vector<int> unet_channels{32, 32, 32, 32};  // one per level
  int bottleneck = 32;
  std::string plan_name() const;         // "flat32", "32-64-128-256" or "custom"
  // Presets: part "joint" (P = 96, 24 joints as in the torch reference; a caller with another
  // skeleton sets params = 4·(J − 1) afterwards) or "root" (P = 7); plan "flat32" or "32-64-128-256".
  static InpaintNetOptions preset(const std::string& part, const std::string& plan = "flat32");
  void validate() const;
  // Parameters the net these options describe holds (validated options; no allocation).
  std::int64_t parameter_count() const;
  std::string to_json() const;
  static InpaintNetOptions from_json(const std::string& json);
};

class UNet : public Module {
 public:
  static constexpr size_t kMaxLevels = 8;  // the skip list lives on the stack (no allocation per forward)
  UNet(const std::vector<int>& chans, int bottleneck, Generator& gen);
  Tensor forward(const Tensor& x) override;  // [N, 1, H, W] -> [N, 1, H, W]
  std::shared_ptr<ModuleList> downs, ups, up_convs;
  std::shared_ptr<MaxPool2d> pool;
  std::shared_ptr<Sequential> bottleneck;
  std::shared_ptr<Conv2d> head;
};

class InpaintNet : public Module {
 public:
  InpaintNet(InpaintNetOptions o, Generator& gen);
  // x [N, T, P] with the gap frames zeroed by the caller -> [N, T, P]
  Tensor forward(const Tensor& x) override;
  InpaintNetOptions options;
  std::shared_ptr<Sequential> frame_enc, frame_dec;
  std::shared_ptr<UNet> unet;
};

}  // namespace choreo::nn
