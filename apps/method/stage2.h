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
#include "apps/method/root_ridge.h"
#include "motion/skeleton.h"
#include "motion/stitch.h"
#include "nn/inpaint_net.h"
#include "nn/layers.h"

namespace choreo::method {

constexpr int kWindow = 192, kGapStart = 64, kGap = 64;

struct InpaintModels {
  std::shared_ptr<nn::InpaintNet> joint, root;
  // Table 3's ablation "without sub-models": one net over [T, P_j + 7] (joint and root parameters
  // side by side) instead of the pair; joint and root are then null. Not saved (an ablation).
  std::shared_ptr<nn::InpaintNet> single;
  // The root sub-model fitted in closed form (root_ridge.h) in place of the root net: it corrects
  // the blend of the root from the blended window's root features. Runs at its own gap only.
  std::shared_ptr<nn::Linear> root_ridge;
  // What the nets see in the gap: "zeroed" (the paper's input) or "blend" (the linear blend they
  // correct). Either way they output a residual that is added to the blend.
  std::string gap_input = "zeroed";
  // The residual is low-passed in time by a Gaussian of this many frames before it is added (0:
  // as the nets output it). The U-Net's stride-2 transposed convolutions give every other frame
  // its own kernel, a frame-to-frame pattern that real motion does not have.
  double residual_sigma = 0;
  bool loaded() const { return (joint && (root || root_ridge)) || single; }
};

// Fills [T, P_j] and [T, 7] (row-major) from frames [start, start + T) of m (clamped at the ends).
void motion_window(const motion::Motion& m, int start, float* joint, float* root);
// The same for a window of `frames` frames ([frames, P_j] and [frames, 7]): the nets are
// convolutional in time, so they run at other gap lengths too.
void motion_window(const motion::Motion& m, int start, int frames, float* joint, float* root);
// Frames [start, start + T) of m as network features, with the gap [start + gs, + G) replaced by
// its linear blend: the base the nets correct (and, with gap_input "blend", what they see).
void blended_window(const motion::Motion& m, int start, int T, int gs, int G, float* joint, float* root);
// Writes the gap frames [gap_start, gap_start + gap_len) of m from network outputs for the window at `start`.
void write_gap(motion::Motion& m, int start, int gap_start, int gap_len, const float* joint, const float* root);

// Runs both nets on N windows of T = nets' frames whose gap [gap_start, gap_start + gap) holds the
// linear blend: base_j [N, T, P_j], base_r [N, T, 7] -> out_j, out_r (base + the nets' residual),
// in batches of 8. Deterministic.
void run_inpaint_nets(InpaintModels& nets, index_t N, int gap_start, int gap, const float* base_j, const float* base_r,
                      float* out_j, float* out_r);
// P_j of the nets (the single net's parameters minus the root's 7).
index_t inpaint_joint_params(const InpaintModels& nets);
// The nets, copied to run on windows of `frames` frames (the copies share no storage with the originals).
InpaintModels nets_at_window(const InpaintModels& nets, int frames);

// Replaces every transition's linear blend by the networks' inpainting (windows at the dance's
// ends are clamped). Deterministic.
void inpaint_transitions(motion::StitchedDance& dance, InpaintModels& models);

// Solves every .c3d capture in `raw_c3d_dir`, in name order (results must not depend on the file
// system's order), into `train`, except the one whose stem is `val_name`, which goes to `val`, and
// those named in `exclude`, which are not read.
void load_captures(const std::string& raw_c3d_dir, const std::string& val_name, std::vector<motion::Motion>* train,
                   std::vector<motion::Motion>* val, const std::vector<std::string>& exclude = {});

// The dance reflected left-right: positions reflected across the world's x–z plane, each Left*
// joint given its Right* partner's rotation (reflected) and vice versa. FK of the result is the
// mirror image of FK of m (on m's skeleton with its sides swapped). Training augmentation.
motion::Motion mirror_motion(const motion::Motion& m);

// Differentiable views of the nets' outputs that the training losses compare (Dims: B batch,
// T window, G gap, gap at window frames [gap_start, gap_start + G)):
//   gap_root_path: root features [B, T, 7] -> [B, G, 3] the gap's root positions (cm, window
//     frame, relative to the frame before the gap), exactly as write_gap integrates them;
//   gap_feet: joint [B, T, P_j] and root [B, T, 7] -> [B, G, 4, 3] the positions (cm, same frame)
//     of LeftFoot, RightFoot, LeftToe and RightToe by forward kinematics on skeleton s.
Tensor gap_root_path(const Tensor& root, int gap_start, int gap);
// The weight of displacement k (window frame gap_start + k, k = 0 .. G) in the gap's root position i
// (i = 0 .. G − 1) as write_gap writes it: integrate, then spread the miss at the frame after the
// gap. The one definition of that map, for gap_root_path and for the ridge root's fit.
inline double gap_path_weight(int i, int k, int G) { return (k <= i ? 1.0 : 0.0) - double(i + 1) / (G + 1); }
// y [B, T, P] low-passed along T: out[b, t] = sum_s w(t − s) y[b, s] / sum_s w(t − s) over the
// window's frames, w a Gaussian of `sigma` frames (sigma 0: y itself). Differentiable.
Tensor smooth_in_time(const Tensor& y, double sigma);
Tensor gap_feet(const Tensor& joint, const Tensor& root, const motion::Skeleton& s, int gap_start, int gap);

struct InpaintTrainOptions {
  int steps = 300;
  int batch = 16;
  double lr = 1e-3;  // Adam
  std::uint64_t seed = 0;
  std::string plan = "flat32";
  int gap = kGap;  // frames; windows are gap + 128 frames with the gap in the middle
  // What the nets see in the gap (InpaintModels::gap_input) and where the losses apply: "window"
  // (every frame, as the paper) or "gap" (the gap frames only; the context is the blend's anyway).
  std::string gap_input = "zeroed", loss_region = "window";
  // Weights: "default" (PyTorch's module defaults) or "he" (kaiming_uniform_ for ReLU, zero biases).
  std::string init = "default";
  bool zero_init = false;  // the last frame-decoder layer starts at zero: the pair starts at the blend
  bool mirror = false;     // add every training capture's mirror image (mirror_motion)
  bool overfit_one_batch = false;  // the diagnostic: train on the first batch only
  // Table 3's ablations: frame_codec = false drops the frame encoder/decoder (the U-Net sees the
  // parameters); sub_models = false trains one net for joints and root together.
  bool frame_codec = true, sub_models = true;
  // Extra loss terms, in cm: the gap's root path as write_gap integrates it (mean distance per
  // frame), and the feet's positions through forward kinematics of both nets' outputs on the
  // training captures' mean skeleton (LeftFoot, RightFoot, LeftToe, RightToe). 0 = off.
  double path_weight = 0, foot_weight = 0;
  // Temporal terms (the nets' outputs jitter from frame to frame where the truth does not):
  // velocity_weight: L1 between the predicted and true frame-to-frame differences of both nets'
  // outputs over every step into, through and out of the gap; foot_velocity_weight: the mean
  // distance (cm/frame) between predicted and true frame-to-frame foot displacements in the gap,
  // through forward kinematics. Where the truth's foot is planted its displacement is zero, so
  // this term is also the contact term: it penalises a foot that slides while the truth's stands.
  double velocity_weight = 0, foot_velocity_weight = 0;
  double residual_sigma = 0;  // InpaintModels::residual_sigma of new nets (frames)
  // The root sub-model: "unet" (trained with the joint net) or "ridge" (fitted in closed form
  // before the joint net trains; root_ridge.h). ridge_lambda < 0: chosen by validation on the
  // training captures; ridge_context and ridge_modes: RootRidgeOptions' context and modes.
  std::string root_model = "unet";
  double ridge_lambda = -1;
  int ridge_context = RootRidgeOptions{}.context, ridge_modes = RootRidgeOptions{}.modes;  // root_ridge.h
  // "constant" or "plateau": ReduceLROnPlateau (halve after `patience` evaluation intervals without
  // a 1 % better mean training loss; the run's log shows the rate). eval_every: steps between evaluations (0 = none); with a
  // log_path each writes one JSON line: train/val joint, root and foot errors as ratios to the blend.
  std::string schedule = "constant";
  int patience = 4, eval_every = 0;
  std::string log_path;
  // Full checkpoints of the pair (both nets, Adam's state, the window sampler's offset, the step)
  // every checkpoint.every steps, as one file; with checkpoint.resume the run continues from one.
  CheckpointPlan checkpoint;
  void validate() const;  // throws std::invalid_argument naming the bad option
};

// Mean errors per gap frame over a set of windows, and the motion-quality measures of the gap
// (eval-inpaint's definitions): skating on the truth's contacts (mm/s) and jerk (m/s^3).
struct InpaintScores {
  int windows = 0;
  double joint_deg = 0, root_mm = 0, foot_mm = 0, skate_mm_s = 0, jerk_m_s3 = 0;
};

struct InpaintReport {
  int steps = 0, train_windows = 0, val_windows = 0;
  double final_joint_loss = 0, final_root_loss = 0;
  // Held-out windows (every 96 frames): the nets and linear blending.
  InpaintScores val_inpaint, val_linear;
};

// Trains both sub-models on random windows of `train` motions; evaluates on every window (hop 96)
// of `val` motions against linear blending. Progress on stderr.
InpaintReport train_inpaint(InpaintModels& models, const std::vector<motion::Motion>& train,
                            const std::vector<motion::Motion>& val, const InpaintTrainOptions& opt);
InpaintReport evaluate_inpaint(InpaintModels& models, const std::vector<motion::Motion>& val, int gap = kGap);

}  // namespace choreo::method
