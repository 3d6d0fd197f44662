// Raw-pointer compute kernels for the heavy ops, in the style of llm.c: each xxx_forward sits next to
// its xxx_backward, backward ADDS into the gradient buffers it is given (nullptr = not wanted), and each
// fast kernel has a naive-loop reference (xxx_forward_ref / xxx_backward_ref, kernels_ref.cpp) that
// tests and benchmarks validate it against. The autograd ops in ops_*.cpp wrap these.
//
// Dims glossary
//   N       batch                         Ci, Co   input / output channels
//   H, W    input height / width          Ho, Wo   output height / width
//   L, Lo   input / output length (1-d)   KH, KW   kernel height / width (K for 1-d)
//   M       rows (leading dims flattened) I, O     linear in / out features
//   B       batch of matrices; a matmul is [M,K] x [K,Nc] -> [M,Nc]
//   T       time steps                    Hd       GRU / LSTM hidden size (gates 3Hd: r, z, n / 4Hd: i, f, g, o)
//   Q       number of quaternions         C        pooling channels
//
// Threading and determinism: OpenMP only over outer loops, each output element computed entirely by
// one iteration, chunks fixed by the problem sizes (never by the thread count), static schedule.
// Sums over the batch (weight/bias gradients) go through per-group partials reduced in a fixed order.
// GEMMs call single-threaded Eigen on fixed tiles, so results are bit-identical at any thread count.
#pragma once
#include <algorithm>
#include <limits>

#include "core/tensor.h"

namespace choreo::kernels {

// ---- GEMM ----------------------------------------------------------------------------------------
// C [M, Nc] = (accumulate ? C : 0) + op(A) · op(B), row-major.
// A is [M, K] (ta = false) or stored as [K, M] (ta = true); B is [K, Nc] (tb = false) or [Nc, K].
// Parallel over fixed output tiles (kGemmTileM x kGemmTileN) when not already inside a parallel region.
constexpr index_t kGemmTileM = 256, kGemmTileN = 2048;

// Weight (and bias) gradients of the convolutions sum over the batch. The samples are cut into
// min(N, kBatchGroups) contiguous groups — a function of N only, never of the thread count — each
// group accumulates its own partial in sample order, and the partials are added in group order
// (kernels_conv.cpp, kernels_direct.cpp).
constexpr index_t kBatchGroups = 16;
void gemm(bool ta, bool tb, index_t M, index_t Nc, index_t K, const real* A, const real* B, real* C, bool accumulate);
// The same with explicit row pitches (lda, ldb, ldc) for sub-matrices, e.g. a column block of C.
void gemm_ld(bool ta, bool tb, index_t M, index_t Nc, index_t K, const real* A, index_t lda, const real* B,
             index_t ldb, real* C, index_t ldc, bool accumulate);
void gemm_ref(bool ta, bool tb, index_t M, index_t Nc, index_t K, const real* A, const real* B, real* C,
              bool accumulate);

// ---- matmul: out [B, M, Nc] = a [B, M, K] · b [B, K, Nc] -----------------------------------------
void matmul_forward(real* out, const real* a, const real* b, index_t B, index_t M, index_t K, index_t Nc);
// da [B, M, K], db [B, K, Nc] (either may be nullptr), dout [B, M, Nc]
void matmul_backward(real* da, real* db, const real* dout, const real* a, const real* b, index_t B, index_t M,
                     index_t K, index_t Nc);
void matmul_forward_ref(real* out, const real* a, const real* b, index_t B, index_t M, index_t K, index_t Nc);
void matmul_backward_ref(real* da, real* db, const real* dout, const real* a, const real* b, index_t B, index_t M,
                         index_t K, index_t Nc);

// ---- linear: out [M, O] = inp [M, I] · weight[O, I]^T + bias [O] (bias may be nullptr) -----------
void linear_forward(real* out, const real* inp, const real* weight, const real* bias, index_t M, index_t I, index_t O);
// dinp [M, I], dweight [O, I], dbias [O] (each may be nullptr), dout [M, O]
void linear_backward(real* dinp, real* dweight, real* dbias, const real* dout, const real* inp, const real* weight,
                     index_t M, index_t I, index_t O);
void linear_forward_ref(real* out, const real* inp, const real* weight, const real* bias, index_t M, index_t I,
                        index_t O);
void linear_backward_ref(real* dinp, real* dweight, real* dbias, const real* dout, const real* inp,
                         const real* weight, index_t M, index_t I, index_t O);

// ---- convolution geometry --------------------------------------------------------------------------
// A 2-d convolution (cross-correlation, like PyTorch) of inp [N, Ci, H, W] with weight [Co, Ci, KH, KW]
// giving out [N, Co, Ho, Wo]. A 1-d convolution is the case H = KH = 1 (stride/pad/dilation 1/0/1 on h).
struct ConvGeom {
  index_t N = 0, Ci = 0, H = 0, W = 0, Co = 0, KH = 0, KW = 0;
  int sh = 1, sw = 1, ph = 0, pw = 0, dh = 1, dw = 1;
  index_t Ho = 0, Wo = 0;  // derived by finish(); <= 0 means the input is too small
  ConvGeom& finish();
};
ConvGeom conv2d_geom(index_t N, index_t Ci, index_t H, index_t W, index_t Co, index_t KH, index_t KW, int stride,
                     int padding);
ConvGeom conv1d_geom(index_t N, index_t Ci, index_t L, index_t Co, index_t K, int stride, int padding, int dilation);

// ---- conv2d: out [N, Co, Ho, Wo] = inp [N, Ci, H, W] ⋆ weight [Co, Ci, KH, KW] + bias [Co] ---------
// im2col per sample, then one GEMM [Co, Ci·KH·KW] x [Ci·KH·KW, Ho·Wo]; parallel over samples.
// relu = true: out = max(conv + bias, 0), fused into the kernel's stores where it can be (the direct
// and polyphase paths), else one pass after — relu(conv2d_forward(...)) in one op.
// saved (may be nullptr): conv2d_saved_size(g) floats (0 for most geometries) the forward fills with
// what the backward would otherwise recompute from inp — a strided 1-d conv's padded phases.
index_t conv2d_saved_size(const ConvGeom& g);
void conv2d_forward(real* out, const real* inp, const real* weight, const real* bias, const ConvGeom& g,
                    bool relu = false, real* saved = nullptr);
// dinp [N, Ci, H, W], dweight [Co, Ci, KH, KW], dbias [Co] (each may be nullptr), dout [N, Co, Ho, Wo].
// Recomputes the im2col columns from inp (cheaper than keeping Ci·KH·KW·Ho·Wo floats per sample).
// overwrite_dinp: dinp holds no gradient yet (maybe not even zeros) — write it instead of adding.
// saved: what the forward saved for this very input, or nullptr.
void conv2d_backward(real* dinp, real* dweight, real* dbias, const real* dout, const real* inp, const real* weight,
                     const ConvGeom& g, bool overwrite_dinp = false, const real* saved = nullptr);
void conv2d_forward_ref(real* out, const real* inp, const real* weight, const real* bias, const ConvGeom& g);
void conv2d_backward_ref(real* dinp, real* dweight, real* dbias, const real* dout, const real* inp,
                         const real* weight, const ConvGeom& g);

// ---- conv1d: out [N, Co, Lo] = inp [N, Ci, L] ⋆ weight [Co, Ci, K] + bias [Co] ----------------------
// Same kernels as conv2d with H = KH = 1 (g from conv1d_geom).
void conv1d_forward(real* out, const real* inp, const real* weight, const real* bias, const ConvGeom& g,
                    bool relu = false, real* saved = nullptr);
void conv1d_backward(real* dinp, real* dweight, real* dbias, const real* dout, const real* inp, const real* weight,
                     const ConvGeom& g, bool overwrite_dinp = false, const real* saved = nullptr);
void conv1d_forward_ref(real* out, const real* inp, const real* weight, const real* bias, const ConvGeom& g);
void conv1d_backward_ref(real* dinp, real* dweight, real* dbias, const real* dout, const real* inp,
                         const real* weight, const ConvGeom& g);

// ---- conv_transpose2d: the adjoint (input gradient) of a conv2d, plus a bias -----------------------
// Here g.Ci, g.H, g.W describe the input [N, Ci, H, W] and g.Co, g.Ho, g.Wo the output [N, Co, Ho, Wo]
// with Ho = (H-1)·s − 2p + KH (dilation 1, no output padding); weight is PyTorch's ConvTranspose2d
// layout [Ci, Co, KH, KW]. Per sample: one GEMM to columns [Co·KH·KW, H·W], then col2im into out.
ConvGeom conv_transpose2d_geom(index_t N, index_t Ci, index_t H, index_t W, index_t Co, index_t KH, index_t KW,
                               int stride, int padding);
// out [N, Co, Ho, Wo], inp [N, Ci, H, W], weight [Ci, Co, KH, KW], bias [Co] or nullptr
void conv_transpose2d_forward(real* out, const real* inp, const real* weight, const real* bias, const ConvGeom& g);
// dinp [N, Ci, H, W], dweight [Ci, Co, KH, KW], dbias [Co] (each may be nullptr), dout [N, Co, Ho, Wo]
void conv_transpose2d_backward(real* dinp, real* dweight, real* dbias, const real* dout, const real* inp,
                               const real* weight, const ConvGeom& g);
void conv_transpose2d_forward_ref(real* out, const real* inp, const real* weight, const real* bias,
                                  const ConvGeom& g);
void conv_transpose2d_backward_ref(real* dinp, real* dweight, real* dbias, const real* dout, const real* inp,
                                   const real* weight, const ConvGeom& g);

// ---- max_pool2d: out [N, C, Ho, Wo] = max over k×k windows (stride s) of inp [N, C, H, W] ----------
// Ho = (H - k)/s + 1. Ties and NaNs: the first maximum (or the first NaN) in row-major window order
// wins, like PyTorch. Backward recomputes the argmax from inp instead of saving indices.
void max_pool2d_forward(real* out, const real* inp, index_t N, index_t C, index_t H, index_t W, int k, int s);
// dinp [N, C, H, W], dout [N, C, Ho, Wo]
void max_pool2d_backward(real* dinp, const real* dout, const real* inp, index_t N, index_t C, index_t H, index_t W,
                         int k, int s);
void max_pool2d_forward_ref(real* out, const real* inp, index_t N, index_t C, index_t H, index_t W, int k, int s);
void max_pool2d_backward_ref(real* dinp, const real* dout, const real* inp, index_t N, index_t C, index_t H,
                             index_t W, int k, int s);

// ---- GRU over a sequence (PyTorch semantics, gate order r, z, n; see core/ops.h) -------------------
// out [N, T, Hd] hidden states; cache [N, T, 4Hd] = per step (r, z, n, W_hn h + b_hn) for backward
// (nullptr in inference); inp [N, T, I]; h0 [N, Hd] or nullptr (zeros); w_ih [3Hd, I];
// w_hh [3Hd, Hd]; b_ih, b_hh [3Hd] or nullptr. The input projection of all N·T rows is one GEMM.
void gru_forward(real* out, real* cache, const real* inp, const real* h0, const real* w_ih, const real* w_hh,
                 const real* b_ih, const real* b_hh, index_t N, index_t T, index_t I, index_t Hd);
// Backward through time. dinp [N, T, I], dh0 [N, Hd], dw_ih [3Hd, I], dw_hh [3Hd, Hd], db_ih, db_hh [3Hd]
// (each may be nullptr), dout [N, T, Hd]; out and cache as written by gru_forward.
void gru_backward(real* dinp, real* dh0, real* dw_ih, real* dw_hh, real* db_ih, real* db_hh, const real* dout,
                  const real* out, const real* cache, const real* inp, const real* h0, const real* w_ih,
                  const real* w_hh, index_t N, index_t T, index_t I, index_t Hd);
void gru_forward_ref(real* out, real* cache, const real* inp, const real* h0, const real* w_ih, const real* w_hh,
                     const real* b_ih, const real* b_hh, index_t N, index_t T, index_t I, index_t Hd);
void gru_backward_ref(real* dinp, real* dh0, real* dw_ih, real* dw_hh, real* db_ih, real* db_hh, const real* dout,
                      const real* out, const real* cache, const real* inp, const real* h0, const real* w_ih,
                      const real* w_hh, index_t N, index_t T, index_t I, index_t Hd);

// ---- LSTM over a sequence (PyTorch semantics, gate order i, f, g, o; see core/ops.h) -----------------
// out [N, T, Hd] hidden states; cache [N, T, 5Hd] = per step (i, f, g, o, c) for backward (nullptr in
// inference); inp [N, T, I]; h0, c0 [N, Hd] or nullptr (zeros); w_ih [4Hd, I]; w_hh [4Hd, Hd];
// b_ih, b_hh [4Hd] or nullptr; peep [3Hd] = (p_i, p_f, p_o) peephole weights or nullptr (none).
// reverse: run t = T−1 … 0 (the backward half of a bidirectional layer); buffers stay indexed by t.
// c_last [N, Hd] or nullptr: gets the cell state after the last step read.
void lstm_forward(real* out, real* cache, const real* inp, const real* h0, const real* c0, const real* w_ih,
                  const real* w_hh, const real* b_ih, const real* b_hh, const real* peep, index_t N, index_t T,
                  index_t I, index_t Hd, bool reverse, real* c_last = nullptr);
// Backward through time. dinp [N, T, I], dh0, dc0 [N, Hd], dw_ih [4Hd, I], dw_hh [4Hd, Hd],
// db_ih, db_hh [4Hd], dpeep [3Hd] (each may be nullptr), dout [N, T, Hd]; out and cache as written by
// lstm_forward.
void lstm_backward(real* dinp, real* dh0, real* dc0, real* dw_ih, real* dw_hh, real* db_ih, real* db_hh,
                   real* dpeep, const real* dout, const real* out, const real* cache, const real* inp, const real* h0,
                   const real* c0, const real* w_ih, const real* w_hh, const real* peep, index_t N, index_t T,
                   index_t I, index_t Hd, bool reverse);
void lstm_forward_ref(real* out, real* cache, const real* inp, const real* h0, const real* c0, const real* w_ih,
                      const real* w_hh, const real* b_ih, const real* b_hh, const real* peep, index_t N, index_t T,
                      index_t I, index_t Hd, bool reverse, real* c_last = nullptr);
void lstm_backward_ref(real* dinp, real* dh0, real* dc0, real* dw_ih, real* dw_hh, real* db_ih, real* db_hh,
                       real* dpeep, const real* dout, const real* out, const real* cache, const real* inp,
                       const real* h0, const real* c0, const real* w_ih, const real* w_hh, const real* peep,
                       index_t N, index_t T, index_t I, index_t Hd, bool reverse);

// ---- geodesic distance between rotations -------------------------------------------------------------
// pred, target [Q, 4] (w, x, y, z). angle [Q] (may be nullptr) gets θ_q = 2·atan2(|v|, |w|) for
// (w, v) = conj(pred_q/|pred_q|) ⊗ target_q; returns Σ_q θ_q (accumulated in double, fixed order).
double geodesic_forward(real* angle, const real* pred, const real* target, index_t Q);
// dpred, dtarget [Q, 4] (either may be nullptr) += scale · dθ_q/d(pred, target). At |v| <= kGeodesicTinyVec
// (zero angle, up to rounding) the gradient through |v| is taken as 0 — a subgradient of the |x|-like
// kink, finite. The threshold sits above the rounding noise of v computed in `real`: 16 ulp of 1.
constexpr double kGeodesicTinyVec = std::max(1e-12, 16.0 * std::numeric_limits<real>::epsilon());
void geodesic_backward(real* dpred, real* dtarget, real scale, const real* pred, const real* target, index_t Q);
double geodesic_forward_ref(real* angle, const real* pred, const real* target, index_t Q);
void geodesic_backward_ref(real* dpred, real* dtarget, real scale, const real* pred, const real* target, index_t Q);

}  // namespace choreo::kernels
