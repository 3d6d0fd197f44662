// Direct (no im2col) AVX-512 convolution kernels for stride-1, "same"-padded convolutions — the
// U-Net's 3×3 convs, its 1×1 head and the frame encoder/decoder's Conv1d(k3) — in the layout of
// core/kernels.h (NCHW, weight [Co, Ci, KH, KW]; a 1-d conv is H = KH = 1). Strategy and blocking are
// explained in docs/performance.md. The plain reference kernels (kernels_ref.cpp) stay the truth
// these are validated against (benchmarks/, tests/core).
//
// Determinism: every output (and every input-gradient) element is computed by one work item in a
// fixed tap order; weight gradients are summed per batch group (groups fixed by N, like
// kernels_conv.cpp) and the group partials added in group order — bit-identical at any thread count.
//
// Only the float, AVX-512 build has these kernels; elsewhere conv_direct_ok() is false.
#pragma once
#include "core/kernels.h"

namespace choreo::kernels {

// True if the direct kernels handle this conv2d/conv1d geometry: float + AVX-512 build, stride 1,
// dilation 1, odd kernels with padding (K−1)/2 on both axes (so Ho = H, Wo = W), KW ≤ 7, W ≥ 16.
bool conv_direct_ok(const ConvGeom& g);

// Same contracts as conv2d_forward / conv2d_backward (backward ADDS into the buffers given, except
// dinp when overwrite_dinp; relu fuses max(·, 0) into the forward's stores).
// inp_padded (1-d convs only): the input already in the kernels' padded layout — [N, Ci, Wp] with
// Wp = conv_direct_pitch(W), sample n channel c at (n·Ci + c)·Wp + pw, zeros around — read in place
// instead of copying each sample into that layout (inp is then not read and may be nullptr).
index_t conv_direct_pitch(index_t W);
void conv_direct_forward(real* out, const real* inp, const real* weight, const real* bias, const ConvGeom& g,
                         bool relu = false, const real* inp_padded = nullptr);
void conv_direct_backward(real* dinp, real* dweight, real* dbias, const real* dout, const real* inp,
                          const real* weight, const ConvGeom& g, bool overwrite_dinp = false,
                          const real* inp_padded = nullptr);
// The input gradient alone; accumulate = false writes dinp instead of adding (for scratch buffers).
void conv_direct_input_grad(real* dinp, const real* dout, const real* weight, const ConvGeom& g, bool accumulate);

// Strided 1-d convs (H = KH = 1, stride s ≥ 2, s·Wo ≥ W) as a stride-1 conv over the input's s
// polyphase components (kernels_polyphase.cpp), when that conv suits the direct kernels (Wo ≥ 16).
bool conv_polyphase_ok(const ConvGeom& g);
// The phases are written once, already padded for the direct kernels; `saved` (may be nullptr), of
// conv_polyphase_saved_size(g) floats, keeps them from the forward for the backward, which then
// does not split the input again (inp is then not read).
index_t conv_polyphase_saved_size(const ConvGeom& g);
void conv_polyphase_forward(real* out, const real* inp, const real* weight, const real* bias, const ConvGeom& g,
                            bool relu = false, real* saved = nullptr);
void conv_polyphase_backward(real* dinp, real* dweight, real* dbias, const real* dout, const real* inp,
                             const real* weight, const ConvGeom& g, bool overwrite_dinp = false,
                             const real* saved = nullptr);

}  // namespace choreo::kernels
