// Strided 1-d convolutions (the CAU music encoder's Conv1d k5 stride 2) run as stride-1 convs on the
// direct kernels, by splitting the input into its s polyphase components (see kernels_direct.h).
//
// Dims: N batch, Ci/Co channels, L input length, Lo output length, K kernel, s stride, p padding;
// the equivalent conv has s·Ci channels of length Lo and kernel K' = 2Q + 1.
//
// Why it is exact: out[w] = Σ_k w[k]·x[s·w + k − p]. Writing k − p = s·q + r (0 ≤ r < s) turns the
// tap into x[s·(w + q) + r] = phase_r[w + q], with phase_r[i] = x[s·i + r]. So the strided conv is a
// stride-1 conv over the s·Ci phase channels with taps q ∈ [−Q, Q] (zero weight where no k maps),
// "same"-padded by Q. Samples past the input's end are zero in the phases, as the padding would be.
#include <algorithm>
#include <cstring>

#include "core/kernels_direct.h"
#include "core/ops_util.h"
#include "core/tensor.h"

namespace choreo::kernels {
namespace {

struct Polyphase {
  index_t s = 0, Q = 0, K2 = 0;  // stride, half-width of the equivalent kernel, its size 2Q + 1
  ConvGeom eq;                    // the equivalent stride-1 geometry
};

index_t floor_div(index_t a, index_t b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }

Polyphase plan(const ConvGeom& g) {
  Polyphase pp;
  pp.s = g.sw;
  pp.Q = std::max(-floor_div(-g.pw, pp.s), floor_div(g.KW - 1 - g.pw, pp.s));
  pp.K2 = 2 * pp.Q + 1;
  ConvGeom& e = pp.eq;
  e.N = g.N, e.Ci = g.Ci * pp.s, e.H = 1, e.W = g.Wo, e.Co = g.Co, e.KH = 1, e.KW = pp.K2;
  e.ph = 0, e.pw = static_cast<int>(pp.Q);
  e.finish();
  return pp;
}

// Per-thread scratch (detail::grow_scratch): the phases, the equivalent kernel's weights, their gradients.
thread_local Buffer tl_phases, tl_weights, tl_dphases, tl_dweights;

// Padded phases [N, Ci·s, Wp] (the direct kernels' padded 1-d layout, Wp = conv_direct_pitch(Lo)):
// channel ci·s + r holds x[n, ci, s·i + r] at column Q + i (zero past the input's end), zeros in the
// Q columns before and in the rest of the row after — split and padded in one pass.
// The branch-free inner loops (full groups of s samples, then the tail) let GCC vectorise them.
void split_phases_padded(real* ph, const real* x, const ConvGeom& g, const Polyphase& pp, index_t Wp) {
  const index_t L = g.W, Lo = g.Wo, s = pp.s, full = L / s, Q = pp.Q;
  detail::parallel_for(g.N * g.Ci * L > detail::kParallelMin, g.N * g.Ci, [&](index_t nc) {
    const real* src = x + nc * L;
    real* rows = ph + nc * s * Wp;
    for (index_t r = 0; r < s; ++r) {  // the margins are a few floats: plain loops, not memset calls
      real* d = rows + r * Wp;
      for (index_t i = 0; i < Q; ++i) d[i] = 0;
      for (index_t i = Q + Lo; i < Wp; ++i) d[i] = 0;
    }
    if (s == 2) {
      real* e = rows + Q;
      real* o = rows + Wp + Q;
      for (index_t i = 0; i < full; ++i) {
        e[i] = src[2 * i];
        o[i] = src[2 * i + 1];
      }
    } else {
      for (index_t r = 0; r < s; ++r)
        for (index_t i = 0; i < full; ++i) rows[r * Wp + Q + i] = src[s * i + r];
    }
    for (index_t r = 0; r < s; ++r)
      for (index_t i = full; i < Lo; ++i) rows[r * Wp + Q + i] = s * i + r < L ? src[s * i + r] : real(0);
  }); // each (n, ci) writes its own rows
}

// The inverse scatter into dx [N, Ci, L]: adding, or writing every element when Overwrite.
template <bool Overwrite>
void merge_phases(real* dx, const real* dph, const ConvGeom& g, const Polyphase& pp) {
  const auto put = [](real& d, real v) {
    if (Overwrite) d = v;
    else d += v;
  };
  const index_t L = g.W, Lo = g.Wo, s = pp.s, full = L / s;
  detail::parallel_for(g.N * g.Ci * L > detail::kParallelMin, g.N * g.Ci, [&](index_t nc) {
    const real* src = dph + nc * s * Lo;
    real* d = dx + nc * L;
    if (s == 2) {
      const real* e = src;
      const real* o = src + Lo;
      for (index_t i = 0; i < full; ++i) {
        put(d[2 * i], e[i]);
        put(d[2 * i + 1], o[i]);
      }
    } else {
      for (index_t r = 0; r < s; ++r)
        for (index_t i = 0; i < full; ++i) put(d[s * i + r], src[r * Lo + i]);
    }
    for (index_t r = 0; r < s; ++r)  // s·Lo >= L (conv_polyphase_ok): this covers the rest of the row
      for (index_t i = full; i < Lo && s * i + r < L; ++i) put(d[s * i + r], src[r * Lo + i]);
  }); // each (n, ci) writes its own row
}

// Equivalent kernel tap (co, ci·s + r, q + Q) <-> original tap (co, ci, k = s·q + r + p), or −1 if no k.
index_t original_tap(index_t r, index_t q, const ConvGeom& g, const Polyphase& pp) {
  const index_t k = pp.s * q + r + g.pw;
  return k >= 0 && k < g.KW ? k : -1;
}

// w2 [Co, Ci·s, K'] from weight [Co, Ci, K].
void pack_weights(real* w2, const real* weight, const ConvGeom& g, const Polyphase& pp) {
  for (index_t co = 0; co < g.Co; ++co)
    for (index_t ci = 0; ci < g.Ci; ++ci)
      for (index_t r = 0; r < pp.s; ++r)
        for (index_t q = -pp.Q; q <= pp.Q; ++q) {
          const index_t k = original_tap(r, q, g, pp);
          w2[((co * g.Ci + ci) * pp.s + r) * pp.K2 + q + pp.Q] = k >= 0 ? weight[(co * g.Ci + ci) * g.KW + k] : real(0);
        }
}

}  // namespace

bool conv_polyphase_ok(const ConvGeom& g) {
  if (!(g.H == 1 && g.KH == 1 && g.Ho == 1 && g.ph == 0 && g.sh == 1 && g.dh == 1 && g.dw == 1 && g.sw >= 2 &&
        g.Wo >= 1))
    return false;
  if (g.sw * g.Wo < g.W) return false;  // every input sample must land in a phase
  const Polyphase pp = plan(g);
  return pp.K2 <= 7 && conv_direct_ok(pp.eq);
}

index_t conv_polyphase_saved_size(const ConvGeom& g) {
  const Polyphase pp = plan(g);
  return pp.eq.N * pp.eq.Ci * conv_direct_pitch(pp.eq.W);
}

void conv_polyphase_forward(real* out, const real* inp, const real* weight, const real* bias, const ConvGeom& g,
                            bool relu, real* saved) {
  const Polyphase pp = plan(g);
  const ConvGeom& e = pp.eq;
  const index_t Wp = conv_direct_pitch(e.W);
  real* ph = saved ? saved : detail::grow_scratch(tl_phases, e.N * e.Ci * Wp);  // [N, Ci·s, Wp], padded
  real* w2 = detail::grow_scratch(tl_weights, e.Co * e.Ci * e.KW);              // [Co, Ci·s, K']
  split_phases_padded(ph, inp, g, pp, Wp);
  pack_weights(w2, weight, g, pp);
  conv_direct_forward(out, nullptr, w2, bias, e, relu, ph);
}

void conv_polyphase_backward(real* dinp, real* dweight, real* dbias, const real* dout, const real* inp,
                             const real* weight, const ConvGeom& g, bool overwrite_dinp, const real* saved) {
  const Polyphase pp = plan(g);
  const ConvGeom& e = pp.eq;
  const index_t Wp = conv_direct_pitch(e.W);
  const index_t nph = e.N * e.Ci * e.W, nw2 = e.Co * e.Ci * e.KW;
  const real* ph = saved;  // the padded phases the forward kept, or split again here
  if (!ph && dweight) {
    real* split = detail::grow_scratch(tl_phases, e.N * e.Ci * Wp);
    split_phases_padded(split, inp, g, pp, Wp);
    ph = split;
  }
  real* w2 = detail::grow_scratch(tl_weights, nw2);
  pack_weights(w2, weight, g, pp);
  real* dph = dinp ? detail::grow_scratch(tl_dphases, nph) : nullptr;
  real* dw2 = dweight ? detail::grow_scratch(tl_dweights, nw2) : nullptr;
  if (dw2) std::memset(dw2, 0, sizeof(real) * static_cast<size_t>(nw2));
  if (dph) conv_direct_input_grad(dph, dout, w2, e, /*accumulate=*/false);  // dph is scratch: no zeroing
  conv_direct_backward(nullptr, dw2, dbias, dout, nullptr, w2, e, false, ph);
  if (dph) {
    if (overwrite_dinp) merge_phases<true>(dinp, dph, g, pp);
    else merge_phases<false>(dinp, dph, g, pp);
  }
  if (dw2)
    for (index_t co = 0; co < g.Co; ++co)
      for (index_t ci = 0; ci < g.Ci; ++ci)
        for (index_t r = 0; r < pp.s; ++r)
          for (index_t q = -pp.Q; q <= pp.Q; ++q) {
            const index_t k = original_tap(r, q, g, pp);
            if (k >= 0) dweight[(co * g.Ci + ci) * g.KW + k] += dw2[((co * g.Ci + ci) * pp.s + r) * pp.K2 + q + pp.Q];
          }
}

}  // namespace choreo::kernels
