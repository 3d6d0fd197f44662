// Stage 2 of ChoreoNet with a learned transition: the spatial-temporal inpainting of the 64-frame
// gap between two neighbouring clips, in a 192-frame window (64 context + 64 gap + 64 context).
//
// Motion → network input, per window of T frames (Dims: T = 192, J = joints, P_j = 4·(J−1), P_r = 7):
//   joint [T, P_j]  local rotations of every non-root joint (w, x, y, z), sign-continuous in time
//   root  [T, 7]    root displacement from the previous frame (cm/frame, x y z) and the root's
//                   global rotation — the window is first turned about the vertical so that its
//                   first frame faces +x (heading invariance), and turned back afterwards.
// The gap frames are zeroed in the input; the network predicts the whole window; only the gap is
// written back (quaternions renormalised; the root path integrated from the frame before the gap
// and its drift spread linearly so it meets the frame after the gap).
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "apps/method/resumable.h"
#include "motion/skeleton.h"
#include "motion/stitch.h"
#include "nn/inpaint_net.h"

namespace choreo::method {

constexpr int kWindow = 192, kGapStart = 64, kGap = 64;

struct InpaintModels {
  std::shared_ptr<nn::InpaintNet> joint, root;
  bool loaded() const { return joint && root; }
};

// Fills [T, P_j] and [T, 7] (row-major) from frames [start, start + T) of m (clamped at the ends).
void motion_window(const motion::Motion& m, int start, float* joint, float* root);
// The same for a window of `frames` frames ([frames, P_j] and [frames, 7]): the nets are
// convolutional in time, so stage-2 evaluation runs them at other gap lengths.
void motion_window(const motion::Motion& m, int start, int frames, float* joint, float* root);
// Writes the gap frames [gap_start, gap_start + gap_len) of m from network outputs for the window at `start`.
void write_gap(motion::Motion& m, int start, int gap_start, int gap_len, const float* joint, const float* root);

// Replaces every transition's linear blend by the networks' inpainting (windows at the dance's
// ends are clamped). Deterministic.
void inpaint_transitions(motion::StitchedDance& dance, InpaintModels& models);

// Solves every .c3d capture in `raw_c3d_dir`, in name order (results must not depend on the file
// system's order), into `train`, except the one whose stem is `val_name`, which goes to `val`.
void load_captures(const std::string& raw_c3d_dir, const std::string& val_name, std::vector<motion::Motion>* train,
                   std::vector<motion::Motion>* val);

struct InpaintTrainOptions {
  int steps = 300;
  int batch = 16;
  double lr = 1e-3;  // Adam
  std::uint64_t seed = 0;
  std::string plan = "flat32";
  // Full checkpoints of the pair (both nets, Adam's state, the window sampler's offset, the step)
  // every checkpoint.every steps, as one file; with checkpoint.resume the run continues from one.
  CheckpointPlan checkpoint;
};

struct InpaintReport {
  int steps = 0, train_windows = 0, val_windows = 0;
  double final_joint_loss = 0, final_root_loss = 0;
  // Mean geodesic error (degrees per joint and gap frame) on held-out windows.
  double val_deg_inpaint = 0, val_deg_linear = 0;
  // Mean root position error (mm per gap frame) on held-out windows.
  double val_root_mm_inpaint = 0, val_root_mm_linear = 0;
};

// Trains both sub-models on random windows of `train` motions; evaluates on every 192-frame window
// (hop 96) of `val` motions against linear blending. Progress on stderr.
InpaintReport train_inpaint(InpaintModels& models, const std::vector<motion::Motion>& train,
                            const std::vector<motion::Motion>& val, const InpaintTrainOptions& opt);
InpaintReport evaluate_inpaint(InpaintModels& models, const std::vector<motion::Motion>& val);


}  // namespace choreo::method
