// LSTM kernels (PyTorch semantics, gate order i, f, g, o), with optional peephole connections (the
// Graves variant madmom's beat networks use) and an optional reversed direction (the backward half of
// a bidirectional layer). A fused forward over the sequence and its backward through time. As in the
// GRU, the input projection of all N·T rows and the weight gradients are each one GEMM; only the
// recurrent product h·W_hhᵀ (and its transpose in backward) runs per step.
//
//   a = W_ih x + b_ih + W_hh h + b_hh                       (4Hd rows: i, f, g, o)
//   i = σ(a_i + p_i ⊙ c),  f = σ(a_f + p_f ⊙ c),  g = tanh(a_g)
//   c' = f ⊙ c + i ⊙ g,    o = σ(a_o + p_o ⊙ c'),  h' = o ⊙ tanh(c')
// p = (p_i, p_f, p_o) [3Hd] are the peephole weights; without them the p terms are absent.
//
// Steps: step s runs at time t = s (forward) or t = T−1−s (reverse); its "previous" state is the
// one at the step before it in that order. Every buffer indexed by time is indexed by t, so a reversed
// layer's outputs line up with its inputs.
#include <algorithm>
#include <cmath>
#include <cstring>

#include "core/fastmath.h"
#include "core/kernels.h"
#include "core/ops_util.h"

namespace choreo::kernels {
namespace {
// One step's gates for one sample: a = input-side row [4Hd], b = recurrent row [4Hd], p = peepholes
// [3Hd] (unused without Peep); h, c [Hd] are the state, updated in place; o [Hd] gets h'.
// Keep: cache [5Hd] gets (i, f, g, o, c'), what the backward needs.
template <bool Keep, bool Peep>
void lstm_gates(const real* __restrict a, const real* __restrict b, const real* __restrict p, real* __restrict h,
                real* __restrict c, real* __restrict o, real* __restrict cache, index_t Hd) {
  for (index_t j = 0; j < Hd; ++j) {
    const real cp = c[j];
    real ai = a[j] + b[j], af = a[Hd + j] + b[Hd + j];
    if constexpr (Peep) ai += p[j] * cp, af += p[Hd + j] * cp;
    const real ig = fast::sigmoid(ai), fg = fast::sigmoid(af);
    const real gg = fast::tanh(a[2 * Hd + j] + b[2 * Hd + j]);
    const real cn = fg * cp + ig * gg;
    real ao = a[3 * Hd + j] + b[3 * Hd + j];
    if constexpr (Peep) ao += p[2 * Hd + j] * cn;
    const real og = fast::sigmoid(ao);
    const real hv = og * fast::tanh(cn);
    c[j] = cn;
    h[j] = hv;
    o[j] = hv;
    if constexpr (Keep) {
      cache[j] = ig;
      cache[Hd + j] = fg;
      cache[2 * Hd + j] = gg;
      cache[3 * Hd + j] = og;
      cache[4 * Hd + j] = cn;
    }
  }
}

// The recurrent product gh [N, 4Hd] = h [N, Hd] · W_hhᵀ (+ b_hh). One or a few sequences make a
// product far too small for a GEMM call to pay off (madmom's networks: 1 × 25 × 100 per step), so
// below a size it runs as a plain loop over wT = W_hhᵀ [Hd, 4Hd] that vectorises over the 4Hd outputs.
// Either way each output sums in an order fixed by the sizes alone.
constexpr index_t kRecurrentLoopMax = index_t(1) << 16;  // N · 4Hd · Hd
bool recurrent_by_loop(index_t N, index_t Hd) { return N * 4 * Hd * Hd <= kRecurrentLoopMax; }

void recurrent_product(real* __restrict gh, const real* __restrict h, const real* w_hh, const real* __restrict wT,
                       const real* b_hh, index_t N, index_t Hd) {
  const index_t G = 4 * Hd;
  if (!wT) {
    linear_forward(gh, h, w_hh, b_hh, N, Hd, G);
    return;
  }
  for (index_t n = 0; n < N; ++n) {
    real* __restrict o = gh + n * G;
    if (b_hh) std::memcpy(o, b_hh, static_cast<size_t>(G) * sizeof(real));
    else std::fill(o, o + G, real(0));
    for (index_t k = 0; k < Hd; ++k) {
      const real hk = h[n * Hd + k];
      const real* __restrict w = wT + k * G;
      for (index_t g = 0; g < G; ++g) o[g] += w[g] * hk;
    }
  }
}

template <bool Keep>
void lstm_gates_dispatch(bool peep, const real* a, const real* b, const real* p, real* h, real* c, real* o,
                         real* cache, index_t Hd) {
  if (peep) lstm_gates<Keep, true>(a, b, p, h, c, o, cache, Hd);
  else lstm_gates<Keep, false>(a, b, p, h, c, o, cache, Hd);
}
}  // namespace

void lstm_forward(real* out, real* cache, const real* inp, const real* h0, const real* c0, const real* w_ih,
                  const real* w_hh, const real* b_ih, const real* b_hh, const real* peep, index_t N, index_t T,
                  index_t I, index_t Hd, bool reverse, real* c_last) {
  const index_t G = 4 * Hd;
  Buffer gi(N * T * G);  // [N, T, 4Hd] input projections of every step
  Buffer gh(N * G);      // [N, 4Hd] recurrent projection of the current step
  Buffer h(N * Hd);      // [N, Hd] current hidden state (contiguous for the GEMM)
  Buffer c(N * Hd);      // [N, Hd] current cell state
  linear_forward(gi.data(), inp, w_ih, b_ih, N * T, I, G);
  if (h0) std::memcpy(h.data(), h0, static_cast<size_t>(N * Hd) * sizeof(real));
  else h.zero();
  if (c0) std::memcpy(c.data(), c0, static_cast<size_t>(N * Hd) * sizeof(real));
  else c.zero();
  Buffer wT(recurrent_by_loop(N, Hd) ? Hd * G : 0);  // [Hd, 4Hd] W_hhᵀ for the small-product loop
  for (index_t g = 0; g < (wT.size() ? G : 0); ++g)
    for (index_t k = 0; k < Hd; ++k) wT.data()[k * G + g] = w_hh[g * Hd + k];
  for (index_t s = 0; s < T; ++s) {
    const index_t t = reverse ? T - 1 - s : s;
    recurrent_product(gh.data(), h.data(), w_hh, wT.size() ? wT.data() : nullptr, b_hh, N, Hd);
    detail::parallel_for(N > 1 && N * Hd > 4096, N, [&](index_t n) {
      const real* a = gi.data() + (n * T + t) * G;
      const real* b = gh.data() + n * G;
      real* o = out + (n * T + t) * Hd;
      if (cache)
        lstm_gates_dispatch<true>(peep, a, b, peep, h.data() + n * Hd, c.data() + n * Hd, o,
                                  cache + (n * T + t) * 5 * Hd, Hd);
      else lstm_gates_dispatch<false>(peep, a, b, peep, h.data() + n * Hd, c.data() + n * Hd, o, nullptr, Hd);
    });
  }
  if (c_last) std::memcpy(c_last, c.data(), static_cast<size_t>(N * Hd) * sizeof(real));
}

void lstm_backward(real* dinp, real* dh0, real* dc0, real* dw_ih, real* dw_hh, real* db_ih, real* db_hh,
                   real* dpeep, const real* dout, const real* out, const real* cache, const real* inp, const real* h0,
                   const real* c0, const real* w_ih, const real* w_hh, const real* peep, index_t N, index_t T,
                   index_t I, index_t Hd, bool reverse) {
  const index_t G = 4 * Hd;
  Buffer da(N * T * G);   // [N, T, 4Hd] gradient w.r.t. the gate pre-activations a (both sides share it)
  Buffer da_t(N * G);     // [N, 4Hd] this step's da, contiguous for the GEMM
  Buffer dh(N * Hd);      // [N, Hd] gradient flowing into the current hidden state from later steps
  Buffer dc(N * Hd);      // [N, Hd] gradient flowing into the current cell state from later steps
  dh.zero();
  dc.zero();
  // The time of the step before step s, or −1 at the first step.
  auto prev_time = [&](index_t s) { return s == 0 ? index_t(-1) : reverse ? T - s : s - 1; };
  for (index_t s = T - 1; s >= 0; --s) {
    const index_t t = reverse ? T - 1 - s : s, tp = prev_time(s);
    detail::parallel_for(N > 1 && N * Hd > 4096, N, [&](index_t n) {
      const index_t row = n * T + t;
      const real* k = cache + row * 5 * Hd;
      const real* cprev = tp >= 0 ? cache + (n * T + tp) * 5 * Hd + 4 * Hd : (c0 ? c0 + n * Hd : nullptr);
      const real* go = dout + row * Hd;
      real* dhn = dh.data() + n * Hd;
      real* dcn = dc.data() + n * Hd;
      real* a = da.data() + row * G;
      real* at = da_t.data() + n * G;
      for (index_t j = 0; j < Hd; ++j) {
        const real ig = k[j], fg = k[Hd + j], gg = k[2 * Hd + j], og = k[3 * Hd + j], cn = k[4 * Hd + j];
        const real cp = cprev ? cprev[j] : real(0);
        const real d = dhn[j] + go[j];
        const real tc = fast::tanh(cn);
        const real dao = d * tc * og * (real(1) - og);
        real dct = dcn[j] + d * og * (real(1) - tc * tc);
        if (peep) dct += dao * peep[2 * Hd + j];
        const real dai = dct * gg * ig * (real(1) - ig);
        const real daf = dct * cp * fg * (real(1) - fg);
        const real dag = dct * ig * (real(1) - gg * gg);
        real dcp = dct * fg;
        if (peep) dcp += dai * peep[j] + daf * peep[Hd + j];
        dcn[j] = dcp;
        a[j] = at[j] = dai;
        a[Hd + j] = at[Hd + j] = daf;
        a[2 * Hd + j] = at[2 * Hd + j] = dag;
        a[3 * Hd + j] = at[3 * Hd + j] = dao;
      }
    });
    gemm(false, false, N, Hd, G, da_t.data(), w_hh, dh.data(), false);  // dh = da_t [N, 4Hd] · W_hh [4Hd, Hd]
  }
  if (dh0)
    for (index_t i = 0; i < N * Hd; ++i) dh0[i] += dh.data()[i];
  if (dc0)
    for (index_t i = 0; i < N * Hd; ++i) dc0[i] += dc.data()[i];
  // Peepholes: summed over rows in (n, t) order, one thread, so the order never depends on threads.
  if (dpeep)
    for (index_t n = 0; n < N; ++n)
      for (index_t s = 0; s < T; ++s) {
        const index_t t = reverse ? T - 1 - s : s, tp = prev_time(s);
        const real* a = da.data() + (n * T + t) * G;
        const real* k = cache + (n * T + t) * 5 * Hd;
        const real* cprev = tp >= 0 ? cache + (n * T + tp) * 5 * Hd + 4 * Hd : (c0 ? c0 + n * Hd : nullptr);
        for (index_t j = 0; j < Hd; ++j) {
          const real cp = cprev ? cprev[j] : real(0);
          dpeep[j] += a[j] * cp;
          dpeep[Hd + j] += a[Hd + j] * cp;
          dpeep[2 * Hd + j] += a[3 * Hd + j] * k[4 * Hd + j];
        }
      }
  // Input side and recurrent side: one GEMM each over all N·T rows.
  linear_backward(dinp, dw_ih, db_ih, da.data(), inp, w_ih, N * T, I, G);
  if (dw_hh || db_hh) {
    Buffer hprev(dw_hh ? N * T * Hd : 0);  // [N, T, Hd] the hidden state each step started from
    if (dw_hh)
      for (index_t n = 0; n < N; ++n)
        for (index_t s = 0; s < T; ++s) {
          const index_t t = reverse ? T - 1 - s : s, tp = prev_time(s);
          real* hp = hprev.data() + (n * T + t) * Hd;
          const real* src = tp >= 0 ? out + (n * T + tp) * Hd : (h0 ? h0 + n * Hd : nullptr);
          if (src) std::memcpy(hp, src, static_cast<size_t>(Hd) * sizeof(real));
          else std::fill(hp, hp + Hd, real(0));
        }
    linear_backward(nullptr, dw_hh, db_hh, da.data(), hprev.data(), w_hh, N * T, Hd, G);
  }
}

}  // namespace choreo::kernels
