// Reference forwards of the two ChoreoNet networks composed from the plain reference kernels
// (core/kernels.h *_ref, double accumulation) and the model's own parameters — what the model-level
// benchmark cases validate the engine's forward against. Batch 1, no autograd. Also the analytic
// multiply-accumulate counts (torch_ref/flops.py's conventions) the cases' GFLOP/s come from.
#pragma once
#include <vector>

#include "nn/cau_predictor.h"
#include "nn/inpaint_net.h"

namespace choreo::bench {

// x [T, P] (one sample) -> [T, P]
std::vector<real> inpaint_forward_ref(const nn::InpaintNet& m, const std::vector<real>& x);
// MACs of one sample's forward (Conv1d / Conv2d / ConvTranspose2d; ReLU, pooling ignored)
double inpaint_macs_per_sample(const nn::InpaintNetOptions& o);

// Greedy decoding of one sequence, batch 1: windows [T, C, W] -> per-step log-probs [T, V] and the
// chosen tokens (the first previous token is SOD).
void cau_greedy_ref(const nn::CAUPredictor& m, const real* windows, int T, std::vector<real>& logp,
                    std::vector<int>& tokens);
// Teacher-forced forward of one sequence: windows [T, C, W], y_prev [T] -> log-probs [T, V]
std::vector<real> cau_forward_ref(const nn::CAUPredictor& m, const real* windows, const std::vector<int>& y_prev);
// MACs of one (window, step): encoder + fuse + GRU + output layer
double cau_macs_per_step(const nn::CAUPredictorOptions& o);

}  // namespace choreo::bench
