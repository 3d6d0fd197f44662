// The root sub-model fitted in closed form: ridge regression from a window's root features near
// its gap to the correction of the gap's root path and rotation over the linear blend. One
// nn::Linear (PyTorch's `weight` [O, I], `bias` [O]), so its file loads in PyTorch as a Linear.
//
// Dims: T = G + 128 window frames, gap at window frames [64, 64 + G), C context frames read on
// each side of it (C <= 64), I = (G + 2C)·7;
//   input   x [I]          the blended window's root features (stage2.h: cm/frame displacement and
//                          the heading-normalised rotation) at window frames [64 − C, 64 + G + C),
//                          flattened frame-major
//   output  r [(G + 1)·7]  the residual added to those features at window frames 64 .. 64 + G: the
//                          displacements into, through and out of the gap and the gap's rotations
//                          (the rotation of the frame after the gap is context, its residual 0)
//
// Why closed form: the root path is a low-dimensional, nearly linear function of the context's
// motion (a dancer keeps travelling the way they were travelling), and a least-squares fit reaches
// it in seconds, where the U-Net fits its training windows and generalises less well.
//
// The fit, per output and jointly for all of them: standardise each input feature over the
// training windows, solve (X'X / n + lambda I) w = X'y / n for the centred targets, and fold the
// standardisation back into weight and bias. Because the prediction is linear in the targets,
// fitting the feature residuals gives the same model as fitting the root path itself (positions
// are a fixed linear map of displacements). The correction is then kept to its slowest shapes over
// the gap (`modes`). lambda is chosen by 5-fold validation over whole training captures (capture
// c in fold c mod 5; the squared error of the gap's root path, in cm), from a fixed grid; every
// sum runs in a fixed order in double, so the fit is the same at any thread count.
#pragma once
#include <memory>
#include <vector>

#include "motion/skeleton.h"
#include "nn/layers.h"

namespace choreo::method {

struct RootRidgeOptions {
  int gap = 64;
  int stride = 4;        // frames between training window starts
  // Context frames read on each side of the gap (1 .. 64). 16: of 8, 16, 32 and 64, the best
  // validated across the training captures (4.10, 4.10, 4.13, 4.15 cm); the held-out capture 19
  // was not consulted.
  int context = 16;
  double lambda = -1;    // < 0: chosen by validation across the training captures from lambda_grid()
  // The correction keeps its `modes` slowest shapes over the gap (see root_ridge.cpp's smoother):
  // a least-squares fit per frame leaves frame-to-frame noise that position errors barely see and
  // jerk and foot skating do. >= gap: no smoothing. 8: chosen on validation capture 17 (modes 4,
  // 8, 16, all: root error 27.2, 27.1, 27.1, 27.1 mm, jerk 177, 187, 233, 1054 m/s^3, the blend's 217).
  int modes = 8;
  static std::vector<double> lambda_grid();
};

struct RootRidgeFit {
  std::shared_ptr<nn::Linear> linear;
  double lambda = 0;
  long windows = 0;
  // The 5-fold validation's root-path RMS (cm per gap frame) for each lambda tried (empty when
  // fixed), and the linear blend's on the same windows.
  std::vector<std::pair<double, double>> cv_rms;
  double cv_blend_rms = 0;
};

// Fits on every window (hop `stride`) of each motion at least G + 128 frames long. group[c] names
// the capture motion c comes from (a mirror image shares its original's), so that validation
// never holds out half of one; empty: every motion is its own.
RootRidgeFit fit_root_ridge(const std::vector<const motion::Motion*>& captures, const RootRidgeOptions& opt,
                            const std::vector<int>& group = {});

// The residual of the root features for N base windows base_r [N, T, 7]: added in place at window
// frames 64 .. 64 + G (T, G and C from the layer's shape). Deterministic.
void apply_root_ridge(nn::Linear& ridge, index_t N, float* base_r);

// G and C of a ridge layer (its output is (G + 1)·7, its input (G + 2C)·7); throws for any other shape.
int root_ridge_gap(const nn::Linear& ridge);
int root_ridge_context(const nn::Linear& ridge);

}  // namespace choreo::method
