// Convolution and pooling kernels: conv2d (and conv1d as its H = 1 case), conv_transpose2d and
// max_pool2d, each forward next to its backward. conv2d_forward / conv2d_backward dispatch: stride-1
// "same" convs go to the direct kernels (kernels_direct.cpp), strided 1-d convs to the polyphase split
// (kernels_polyphase.cpp) — both in the float AVX-512 build only — and every other geometry, and every
// conv of the double build, to im2col + the tiled GEMM here. conv_transpose2d always runs im2col + GEMM.
//
// Threading: forward and the input gradient split by sample (each out[n] / dinp[n] is one iteration's).
// Weight gradients sum over the batch: samples are cut into min(N, kBatchGroups) contiguous groups (a
// function of N only), each group accumulates its own partial in sample order, and the partials are
// then added in group order — the same arithmetic at any thread count. Bias gradients split by output
// channel.
#include <algorithm>
#include <cmath>
#include <cstring>

#include "core/kernels.h"
#include "core/kernels_direct.h"
#include "core/ops_util.h"

namespace choreo::kernels {

ConvGeom& ConvGeom::finish() {
  Ho = (H + 2 * ph - dh * (KH - 1) - 1) / sh + 1;
  Wo = (W + 2 * pw - dw * (KW - 1) - 1) / sw + 1;
  if (H + 2 * ph - dh * (KH - 1) - 1 < 0) Ho = 0;
  if (W + 2 * pw - dw * (KW - 1) - 1 < 0) Wo = 0;
  return *this;
}

ConvGeom conv2d_geom(index_t N, index_t Ci, index_t H, index_t W, index_t Co, index_t KH, index_t KW, int stride,
                     int padding) {
  ConvGeom g;
  g.N = N, g.Ci = Ci, g.H = H, g.W = W, g.Co = Co, g.KH = KH, g.KW = KW;
  g.sh = g.sw = stride;
  g.ph = g.pw = padding;
  return g.finish();
}

ConvGeom conv1d_geom(index_t N, index_t Ci, index_t L, index_t Co, index_t K, int stride, int padding, int dilation) {
  ConvGeom g;
  g.N = N, g.Ci = Ci, g.H = 1, g.W = L, g.Co = Co, g.KH = 1, g.KW = K;
  g.sw = stride;
  g.pw = padding;
  g.dw = dilation;
  return g.finish();
}

ConvGeom conv_transpose2d_geom(index_t N, index_t Ci, index_t H, index_t W, index_t Co, index_t KH, index_t KW,
                               int stride, int padding) {
  ConvGeom g;
  g.N = N, g.Ci = Ci, g.H = H, g.W = W, g.Co = Co, g.KH = KH, g.KW = KW;
  g.sh = g.sw = stride;
  g.ph = g.pw = padding;
  g.Ho = std::max<index_t>(0, (H - 1) * stride - 2 * padding + KH);
  g.Wo = std::max<index_t>(0, (W - 1) * stride - 2 * padding + KW);
  return g;
}

namespace {

// Below this many multiply-adds a convolution runs on one thread (forking would cost more). This only
// decides who computes each work item, never what an item computes.
constexpr double kParallelMacs = double(1 << 18);
inline double conv_macs(const ConvGeom& g) { return double(g.N) * g.Co * g.Ci * g.KH * g.KW * g.Ho * g.Wo; }

// The patch geometry of im2col: an image [C, H, W] seen through KH×KW windows (stride, padding,
// dilation) at OH×OW positions. Column matrix: [C·KH·KW, OH·OW].
struct Patch {
  index_t C, H, W, KH, KW;
  int sh, sw, ph, pw, dh, dw;
  index_t OH, OW;
  bool identity() const {  // a 1×1, stride-1, unpadded conv: the columns are the image itself
    return KH == 1 && KW == 1 && sh == 1 && sw == 1 && ph == 0 && pw == 0 && OH == H && OW == W;
  }
};

Patch conv_patch(const ConvGeom& g) { return {g.Ci, g.H, g.W, g.KH, g.KW, g.sh, g.sw, g.ph, g.pw, g.dh, g.dw, g.Ho, g.Wo}; }
// For the transposed conv, the "image" is its output [Co, Ho, Wo] and the positions its input H×W.
Patch transposed_patch(const ConvGeom& g) { return {g.Co, g.Ho, g.Wo, g.KH, g.KW, g.sh, g.sw, g.ph, g.pw, 1, 1, g.H, g.W}; }

// The range of output positions o in [0, O) whose tap i = o·s − p + k·d lands inside [0, n).
inline void valid_range(index_t O, index_t n, int s, int p, index_t k, int d, index_t& lo, index_t& hi) {
  const index_t off = k * d - p;  // i = o·s + off
  lo = off >= 0 ? 0 : (-off + s - 1) / s;
  hi = (n - off + s - 1) / s;  // first o with o·s + off >= n
  if (n - off <= 0) hi = 0;
  hi = std::min(hi, O);
  if (lo > hi) lo = hi;
}

// Output positions are processed in chunks of kChunkFloats / (C·KH·KW) (a multiple of 32, at least
// 64), so the columns of a whole large sample (21 MB for 32×192×96 with 3×3) never exist at once and
// the scratch stays small. Chunks much smaller than this measured slower (GEMM packing overhead).
// The chunk size depends only on the problem, so the GEMM sizes never depend on the thread count.
constexpr index_t kChunkFloats = index_t(1024) * 1024;
index_t chunk_positions(const Patch& p) {
  const index_t ck = std::max<index_t>(1, p.C * p.KH * p.KW);
  const index_t cp = std::max<index_t>(64, kChunkFloats / ck / 32 * 32);
  return std::max<index_t>(1, std::min(cp, p.OH * p.OW));
}

// Calls seg(oh, a, b, base) for each output row oh meeting positions [p0, p1): the row's columns
// ow in [a, b) sit at column index base + ow of a chunk starting at p0.
template <class F>
inline void for_rows(const Patch& p, index_t p0, index_t p1, F&& seg) {
  for (index_t oh = p0 / p.OW; oh * p.OW < p1; ++oh) {
    const index_t a = std::max(p0, oh * p.OW) - oh * p.OW, b = std::min(p1, (oh + 1) * p.OW) - oh * p.OW;
    seg(oh, a, b, oh * p.OW - p0);
  }
}

// col [C·KH·KW, p1 − p0] = the patches of img [C, H, W] at output positions [p0, p1)
void im2col(const real* img, real* col, const Patch& p, index_t p0, index_t p1) {
  const index_t cp = p1 - p0;
  for (index_t c = 0; c < p.C; ++c)
    for (index_t kh = 0; kh < p.KH; ++kh)
      for (index_t kw = 0; kw < p.KW; ++kw) {
        real* row = col + ((c * p.KH + kh) * p.KW + kw) * cp;
        index_t w_lo, w_hi;
        valid_range(p.OW, p.W, p.sw, p.pw, kw, p.dw, w_lo, w_hi);
        const index_t off = kw * p.dw - p.pw;  // tap (oh, ow) reads column ow·sw + off of input row ih
        for_rows(p, p0, p1, [&](index_t oh, index_t a, index_t b, index_t base) {
          real* r = row + base + a;  // r[ow − a] is column ow
          const index_t ih = oh * p.sh - p.ph + kh * p.dh;
          if (ih < 0 || ih >= p.H) {
            std::fill(r, r + (b - a), real(0));
            return;
          }
          const real* src = img + (c * p.H + ih) * p.W;
          const index_t lo = std::min(std::max(w_lo, a), b), hi = std::max(std::min(w_hi, b), lo);
          std::fill(r, r + (lo - a), real(0));
          if (p.sw == 1) {
            if (hi > lo) std::memcpy(r + (lo - a), src + lo + off, static_cast<size_t>(hi - lo) * sizeof(real));
          } else {
            for (index_t ow = lo; ow < hi; ++ow) r[ow - a] = src[ow * p.sw + off];
          }
          std::fill(r + (hi - a), r + (b - a), real(0));
        });
      }
}

// img [C, H, W] += the columns col [C·KH·KW, p1 − p0] scattered back (the adjoint of im2col). Serial
// within the image, rows in a fixed order.
void col2im_add(const real* col, real* img, const Patch& p, index_t p0, index_t p1) {
  const index_t cp = p1 - p0;
  for (index_t c = 0; c < p.C; ++c)
    for (index_t kh = 0; kh < p.KH; ++kh)
      for (index_t kw = 0; kw < p.KW; ++kw) {
        const real* row = col + ((c * p.KH + kh) * p.KW + kw) * cp;
        index_t w_lo, w_hi;
        valid_range(p.OW, p.W, p.sw, p.pw, kw, p.dw, w_lo, w_hi);
        const index_t off = kw * p.dw - p.pw;
        for_rows(p, p0, p1, [&](index_t oh, index_t a, index_t b, index_t base) {
          const index_t ih = oh * p.sh - p.ph + kh * p.dh;
          if (ih < 0 || ih >= p.H) return;
          const real* r = row + base + a;
          real* dst = img + (c * p.H + ih) * p.W;
          const index_t lo = std::min(std::max(w_lo, a), b), hi = std::max(std::min(w_hi, b), lo);
          for (index_t ow = lo; ow < hi; ++ow) dst[ow * p.sw + off] += r[ow - a];
        });
      }
}

thread_local Buffer tl_col, tl_dcol;  // im2col columns and their gradient (detail::grow_scratch)

// dbias[co] += Σ_n Σ_p dout[n, co, p], dout [N, Co, P]: split by channel, samples in order.
void bias_grad(real* dbias, const real* dout, index_t N, index_t Co, index_t P) {
  detail::parallel_for(Co > 1 && N * Co * P > detail::kParallelMin, Co, [&](index_t co) {
    real s = 0;
    for (index_t n = 0; n < N; ++n) {
      const real* d = dout + (n * Co + co) * P;
      for (index_t i = 0; i < P; ++i) s += d[i];
    }
    dbias[co] += s;
  });
}

void add_bias(real* out, const real* bias, index_t Co, index_t P) {
  for (index_t co = 0; co < Co; ++co) {
    real* o = out + co * P;
    for (index_t i = 0; i < P; ++i) o[i] += bias[co];
  }
}

// dweight [len] += Σ_g partial [G, len], groups in order; split by element.
void reduce_partials(real* dweight, const real* partial, index_t G, index_t len) {
  detail::parallel_for(G * len > detail::kParallelMin, len, [&](index_t j) {
    real s = dweight[j];
    for (index_t gi = 0; gi < G; ++gi) s += partial[gi * len + j];
    dweight[j] = s;
  });
}

// Samples [begin, end) of group gi when N samples are cut into G contiguous groups.
inline void group_range(index_t N, index_t G, index_t gi, index_t& begin, index_t& end) {
  begin = gi * N / G;
  end = (gi + 1) * N / G;
}

}  // namespace

// ---- conv2d -----------------------------------------------------------------------------------------

namespace {

void relu_in_place(real* x, index_t n) {
  detail::parallel_for(n > detail::kParallelMin, n, [&](index_t i) { x[i] = x[i] > 0 ? x[i] : real(0); });
}

// im2col + GEMM (and 1×1 as a plain GEMM): every geometry the direct kernels do not take.
void conv2d_forward_gemm(real* out, const real* inp, const real* weight, const real* bias, const ConvGeom& g) {
  const Patch pt = conv_patch(g);
  const index_t CK = g.Ci * g.KH * g.KW, P = g.Ho * g.Wo, HW = g.H * g.W;
  const bool big = conv_macs(g) > kParallelMacs;
  (void)big;
  if (pt.identity()) {  // 1×1: out[n] = weight · inp[n] directly
    detail::parallel_for(g.N > 1 && big, g.N, [&](index_t n) {
      gemm(false, false, g.Co, P, CK, weight, inp + n * g.Ci * HW, out + n * g.Co * P, false);
      if (bias) add_bias(out + n * g.Co * P, bias, g.Co, P);
    });
    return;
  }
  // One work item per (sample, chunk of output positions): each writes its own block of out.
  const index_t cp = chunk_positions(pt), chunks = (P + cp - 1) / cp;
  detail::parallel_for(g.N * chunks > 1 && big, g.N * chunks, [&](index_t item) {
    const index_t n = item / chunks, p0 = (item % chunks) * cp, p1 = std::min(P, p0 + cp);
    real* col = detail::grow_scratch(tl_col, CK * cp);  // [CK, p1 − p0]
    im2col(inp + n * g.Ci * HW, col, pt, p0, p1);
    real* o = out + n * g.Co * P + p0;  // [Co, p1 − p0] with row pitch P
    gemm_ld(false, false, g.Co, p1 - p0, CK, weight, CK, col, p1 - p0, o, P, false);
    if (bias)
      for (index_t co = 0; co < g.Co; ++co)
        for (index_t i = 0; i < p1 - p0; ++i) o[co * P + i] += bias[co];
  });
}

// Adds into dinp, dweight, dbias.
void conv2d_backward_gemm(real* dinp, real* dweight, real* dbias, const real* dout, const real* inp,
                          const real* weight, const ConvGeom& g) {
  const Patch pt = conv_patch(g);
  const index_t CK = g.Ci * g.KH * g.KW, P = g.Ho * g.Wo, HW = g.H * g.W, WL = g.Co * CK;
  const bool ident = pt.identity();
  const index_t cp = ident ? P : chunk_positions(pt), chunks = (P + cp - 1) / cp;
  const index_t G = std::min(g.N, kBatchGroups);
  Buffer partial(dweight ? G * WL : 0);  // [G, Co, CK] per-group weight gradients
  if (dinp || dweight) {
    detail::parallel_for(G > 1 && conv_macs(g) > kParallelMacs, G, [&](index_t gi) {
      index_t n0, n1;
      group_range(g.N, G, gi, n0, n1);
      for (index_t n = n0; n < n1; ++n)
        for (index_t c = 0; c < chunks; ++c) {
          const index_t p0 = c * cp, p1 = std::min(P, p0 + cp), np = p1 - p0;
          const real* d = dout + n * g.Co * P + p0;  // [Co, np] with row pitch P
          const real* x = inp + n * g.Ci * HW;
          real* dx = dinp ? dinp + n * g.Ci * HW : nullptr;
          if (dweight) {
            const real* col = x;
            if (!ident) {
              real* cb = detail::grow_scratch(tl_col, CK * cp);
              im2col(x, cb, pt, p0, p1);
              col = cb;
            }
            // partial[gi] (+)= d [Co, np] · colᵀ [np, CK], in (sample, chunk) order
            gemm_ld(false, true, g.Co, CK, np, d, P, col, ident ? P : np, partial.data() + gi * WL, CK,
                    n > n0 || c > 0);
          }
          if (dx) {
            if (ident) {
              gemm_ld(true, false, CK, np, g.Co, weight, CK, d, P, dx, P, true);  // dx += weightᵀ · d
            } else {
              real* dcol = detail::grow_scratch(tl_dcol, CK * cp);
              gemm_ld(true, false, CK, np, g.Co, weight, CK, d, P, dcol, np, false);  // dcol = weightᵀ · d
              col2im_add(dcol, dx, pt, p0, p1);
            }
          }
        }
    });
  }
  if (dweight) reduce_partials(dweight, partial.data(), G, WL);
  if (dbias) bias_grad(dbias, dout, g.N, g.Co, P);
}

}  // namespace

index_t conv2d_saved_size(const ConvGeom& g) {
  return !conv_direct_ok(g) && conv_polyphase_ok(g) ? conv_polyphase_saved_size(g) : 0;
}

void conv2d_forward(real* out, const real* inp, const real* weight, const real* bias, const ConvGeom& g, bool relu,
                    real* saved) {
  // Stride-1 "same" convs with W >= 16 go to the direct AVX-512 kernels (kernels_direct.h).
  if (conv_direct_ok(g)) return conv_direct_forward(out, inp, weight, bias, g, relu);
  if (conv_polyphase_ok(g)) return conv_polyphase_forward(out, inp, weight, bias, g, relu, saved);
  conv2d_forward_gemm(out, inp, weight, bias, g);
  if (relu) relu_in_place(out, g.N * g.Co * g.Ho * g.Wo);
}

void conv2d_backward(real* dinp, real* dweight, real* dbias, const real* dout, const real* inp, const real* weight,
                     const ConvGeom& g, bool overwrite_dinp, const real* saved) {
  if (conv_direct_ok(g)) return conv_direct_backward(dinp, dweight, dbias, dout, inp, weight, g, overwrite_dinp);
  if (conv_polyphase_ok(g))
    return conv_polyphase_backward(dinp, dweight, dbias, dout, inp, weight, g, overwrite_dinp, saved);
  if (dinp && overwrite_dinp) std::memset(dinp, 0, sizeof(real) * static_cast<size_t>(g.N * g.Ci * g.H * g.W));
  conv2d_backward_gemm(dinp, dweight, dbias, dout, inp, weight, g);
}

// ---- conv1d: the H = KH = 1 case of conv2d ------------------------------------------------------------

void conv1d_forward(real* out, const real* inp, const real* weight, const real* bias, const ConvGeom& g, bool relu,
                    real* saved) {
  conv2d_forward(out, inp, weight, bias, g, relu, saved);
}
void conv1d_backward(real* dinp, real* dweight, real* dbias, const real* dout, const real* inp, const real* weight,
                     const ConvGeom& g, bool overwrite_dinp, const real* saved) {
  conv2d_backward(dinp, dweight, dbias, dout, inp, weight, g, overwrite_dinp, saved);
}

// ---- conv_transpose2d ------------------------------------------------------------------------------

// Here the columns index the *input* positions (H·W), chunked like conv2d's output positions; col2im
// of different chunks of one sample can touch the same output pixel, so a sample is one work item.
void conv_transpose2d_forward(real* out, const real* inp, const real* weight, const real* bias, const ConvGeom& g) {
  const Patch pt = transposed_patch(g);
  const index_t CK = g.Co * g.KH * g.KW, HW = g.H * g.W, P = g.Ho * g.Wo;
  const index_t cp = chunk_positions(pt), chunks = (HW + cp - 1) / cp;
  detail::parallel_for(g.N > 1 && conv_macs(g) > kParallelMacs, g.N, [&](index_t n) {
    real* o = out + n * g.Co * P;
    std::fill(o, o + g.Co * P, real(0));
    for (index_t c = 0; c < chunks; ++c) {
      const index_t p0 = c * cp, p1 = std::min(HW, p0 + cp);
      real* col = detail::grow_scratch(tl_col, CK * cp);
      // col [CK, p1 − p0] = weightᵀ (weight stored [Ci, CK]) · inp[n][:, p0:p1]
      gemm_ld(true, false, CK, p1 - p0, g.Ci, weight, CK, inp + n * g.Ci * HW + p0, HW, col, p1 - p0, false);
      col2im_add(col, o, pt, p0, p1);
    }
    if (bias) add_bias(o, bias, g.Co, P);
  });
}

void conv_transpose2d_backward(real* dinp, real* dweight, real* dbias, const real* dout, const real* inp,
                               const real* weight, const ConvGeom& g) {
  const Patch pt = transposed_patch(g);
  const index_t CK = g.Co * g.KH * g.KW, HW = g.H * g.W, P = g.Ho * g.Wo, WL = g.Ci * CK;
  const index_t cp = chunk_positions(pt), chunks = (HW + cp - 1) / cp;
  const index_t G = std::min(g.N, kBatchGroups);
  Buffer partial(dweight ? G * WL : 0);  // [G, Ci, CK]
  if (dinp || dweight) {
    detail::parallel_for(G > 1 && conv_macs(g) > kParallelMacs, G, [&](index_t gi) {
      index_t n0, n1;
      group_range(g.N, G, gi, n0, n1);
      for (index_t n = n0; n < n1; ++n)
        for (index_t c = 0; c < chunks; ++c) {
          const index_t p0 = c * cp, p1 = std::min(HW, p0 + cp), np = p1 - p0;
          real* dcol = detail::grow_scratch(tl_dcol, CK * cp);
          im2col(dout + n * g.Co * P, dcol, pt, p0, p1);  // dcol [CK, np]
          // dinp[n][:, p0:p1] [Ci, np] += weight [Ci, CK] · dcol [CK, np]
          if (dinp) gemm_ld(false, false, g.Ci, np, CK, weight, CK, dcol, np, dinp + n * g.Ci * HW + p0, HW, true);
          // partial[gi] [Ci, CK] (+)= inp[n][:, p0:p1] [Ci, np] · dcolᵀ [np, CK]
          if (dweight)
            gemm_ld(false, true, g.Ci, CK, np, inp + n * g.Ci * HW + p0, HW, dcol, np, partial.data() + gi * WL, CK,
                    n > n0 || c > 0);
        }
    });
  }
  if (dweight) reduce_partials(dweight, partial.data(), G, WL);
  if (dbias) bias_grad(dbias, dout, g.N, g.Co, P);
}

// ---- max_pool2d -----------------------------------------------------------------------------------
// One (n, c) plane per iteration. The argmax is the first maximum in window order (a NaN wins).

namespace {
inline index_t window_argmax(const real* x, index_t W, index_t oh, index_t ow, int k, int s) {
  index_t best = (oh * s) * W + ow * s;
  real bv = x[best];
  for (int i = 0; i < k; ++i)
    for (int j = 0; j < k; ++j) {
      const index_t idx = (oh * s + i) * W + ow * s + j;
      const real v = x[idx];
      if (v > bv || (std::isnan(v) && !std::isnan(bv))) {
        bv = v;
        best = idx;
      }
    }
  return best;
}
}  // namespace

// k = s = 2, the U-Net's pooling: windows do not overlap, so each output row reads two input rows
// and each input element gets the gradient of at most one window. The four candidates are compared
// with the same rule in the same order as window_argmax, written as selects so the loops vectorise.
namespace {
// The window-order rule: candidate v (window position vi) replaces the best so far if larger, or if
// it is the first NaN.
// (The position is kept as a real, not an int, so every lane of the vectorised loop is one width.)
inline void take(real v, real vi, real& bv, real& bi) {
  const bool t = v > bv || (v != v && bv == bv);
  bv = t ? v : bv;
  bi = t ? vi : bi;
}
void pool2_row_forward(real* __restrict o, const real* __restrict x0, const real* __restrict x1, index_t Wo) {
  for (index_t ow = 0; ow < Wo; ++ow) {
    real bv = x0[2 * ow], bi = 0;
    take(x0[2 * ow + 1], 1, bv, bi);
    take(x1[2 * ow], 2, bv, bi);
    take(x1[2 * ow + 1], 3, bv, bi);
    o[ow] = bv;
  }
}
void pool2_row_backward(real* __restrict dx0, real* __restrict dx1, const real* __restrict d,
                        const real* __restrict x0, const real* __restrict x1, index_t Wo) {
  // Two loops per chunk of outputs: the first picks each window's gradient per position into
  // contiguous arrays, the second adds them in (every element, three of the four with 0). In one
  // loop the compiler turns the adds into conditional stores, which do not vectorise at stride 2.
  constexpr index_t kChunk = 64;
  real g0[kChunk], g1[kChunk], g2[kChunk], g3[kChunk];  // [chunk] per window position
  for (index_t c0 = 0; c0 < Wo; c0 += kChunk) {
    const index_t n = std::min(kChunk, Wo - c0);
    for (index_t i = 0; i < n; ++i) {
      const index_t ow = c0 + i;
      real bv = x0[2 * ow], bi = 0;
      take(x0[2 * ow + 1], 1, bv, bi);
      take(x1[2 * ow], 2, bv, bi);
      take(x1[2 * ow + 1], 3, bv, bi);
      const real g = d[ow];
      g0[i] = bi == 0 ? g : real(0);
      g1[i] = bi == 1 ? g : real(0);
      g2[i] = bi == 2 ? g : real(0);
      g3[i] = bi == 3 ? g : real(0);
    }
    real* __restrict y0 = dx0 + 2 * c0;
    real* __restrict y1 = dx1 + 2 * c0;
    for (index_t i = 0; i < n; ++i) {
      y0[2 * i] += g0[i];
      y0[2 * i + 1] += g1[i];
      y1[2 * i] += g2[i];
      y1[2 * i + 1] += g3[i];
    }
  }
}
}  // namespace

void max_pool2d_forward(real* out, const real* inp, index_t N, index_t C, index_t H, index_t W, int k, int s) {
  const index_t Ho = (H - k) / s + 1, Wo = (W - k) / s + 1;
  detail::parallel_for(N * C > 1 && N * C * H * W > detail::kParallelMin, N * C, [&](index_t pl) {
    const real* x = inp + pl * H * W;
    real* o = out + pl * Ho * Wo;
    if (k == 2 && s == 2) {
      for (index_t oh = 0; oh < Ho; ++oh) pool2_row_forward(o + oh * Wo, x + 2 * oh * W, x + (2 * oh + 1) * W, Wo);
      return;
    }
    for (index_t oh = 0; oh < Ho; ++oh)
      for (index_t ow = 0; ow < Wo; ++ow) o[oh * Wo + ow] = x[window_argmax(x, W, oh, ow, k, s)];
  });
}

void max_pool2d_backward(real* dinp, const real* dout, const real* inp, index_t N, index_t C, index_t H, index_t W,
                         int k, int s) {
  const index_t Ho = (H - k) / s + 1, Wo = (W - k) / s + 1;
  detail::parallel_for(N * C > 1 && N * C * H * W > detail::kParallelMin, N * C, [&](index_t pl) {
    const real* x = inp + pl * H * W;
    const real* d = dout + pl * Ho * Wo;
    real* dx = dinp + pl * H * W;
    if (k == 2 && s == 2) {
      for (index_t oh = 0; oh < Ho; ++oh)
        pool2_row_backward(dx + 2 * oh * W, dx + (2 * oh + 1) * W, d + oh * Wo, x + 2 * oh * W, x + (2 * oh + 1) * W,
                           Wo);
      return;
    }
    for (index_t oh = 0; oh < Ho; ++oh)
      for (index_t ow = 0; ow < Wo; ++ow) dx[window_argmax(x, W, oh, ow, k, s)] += d[oh * Wo + ow];
  });
}

}  // namespace choreo::kernels
