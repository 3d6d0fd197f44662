// GRU kernels (PyTorch semantics, gate order r, z, n): a fused forward over the sequence and its
// backward through time. The input projection of all N·T rows and the weight gradients are each one
// GEMM; only the recurrent product h·W_hhᵀ (and its transpose in backward) runs per step.
//
//   r = σ(gi_r + gh_r),  z = σ(gi_z + gh_z),  n = tanh(gi_n + r ⊙ gh_n),  h' = (1 − z) ⊙ n + z ⊙ h
//   with gi = W_ih x + b_ih and gh = W_hh h + b_hh (3Hd rows each: r, z, n).
#include <algorithm>
#include <cmath>
#include <cstring>

#include "core/fastmath.h"
#include "core/kernels.h"
#include "core/ops_util.h"

namespace choreo::kernels {
namespace {
// One step's gates for one sample: a = gi row [3Hd], b = gh row [3Hd]; h [Hd] is updated in place
// and copied to o [Hd]; Keep: cache [4Hd] gets (r, z, n, gh_n), what the backward needs. A function
// of its own with __restrict pointers and no branch inside, so the loop vectorises (without them the
// compiler gives up on the run-time overlap checks and runs libm-free but scalar code).
template <bool Keep>
void gru_gates(const real* __restrict a, const real* __restrict b, real* __restrict h, real* __restrict o,
               real* __restrict cache, index_t Hd) {
  for (index_t j = 0; j < Hd; ++j) {
    const real r = fast::sigmoid(a[j] + b[j]);
    const real z = fast::sigmoid(a[Hd + j] + b[Hd + j]);
    const real ghn = b[2 * Hd + j];
    const real nn = fast::tanh(a[2 * Hd + j] + r * ghn);
    const real hv = (real(1) - z) * nn + z * h[j];
    h[j] = hv;
    o[j] = hv;
    if constexpr (Keep) {
      cache[j] = r;
      cache[Hd + j] = z;
      cache[2 * Hd + j] = nn;
      cache[3 * Hd + j] = ghn;
    }
  }
}
}  // namespace

void gru_forward(real* out, real* cache, const real* inp, const real* h0, const real* w_ih, const real* w_hh,
                 const real* b_ih, const real* b_hh, index_t N, index_t T, index_t I, index_t Hd) {
  const index_t G = 3 * Hd;
  Buffer gi(N * T * G);  // [N, T, 3Hd] input projections of every step
  Buffer gh(N * G);      // [N, 3Hd] recurrent projection of the current step
  Buffer h(N * Hd);      // [N, Hd] current hidden state (contiguous for the GEMM)
  linear_forward(gi.data(), inp, w_ih, b_ih, N * T, I, G);
  if (h0) std::memcpy(h.data(), h0, static_cast<size_t>(N * Hd) * sizeof(real));
  else h.zero();
  for (index_t t = 0; t < T; ++t) {
    linear_forward(gh.data(), h.data(), w_hh, b_hh, N, Hd, G);
    detail::parallel_for(N > 1 && N * Hd > 4096, N, [&](index_t n) {
      const real* a = gi.data() + (n * T + t) * G;
      const real* b = gh.data() + n * G;
      real* hn = h.data() + n * Hd;
      real* o = out + (n * T + t) * Hd;
      if (cache) gru_gates<true>(a, b, hn, o, cache + (n * T + t) * 4 * Hd, Hd);
      else gru_gates<false>(a, b, hn, o, nullptr, Hd);
    });
  }
}

void gru_backward(real* dinp, real* dh0, real* dw_ih, real* dw_hh, real* db_ih, real* db_hh, const real* dout,
                  const real* out, const real* cache, const real* inp, const real* h0, const real* w_ih,
                  const real* w_hh, index_t N, index_t T, index_t I, index_t Hd) {
  const index_t G = 3 * Hd;
  Buffer dgi(N * T * G);     // [N, T, 3Hd] gradient w.r.t. gi (pre-activations from the input side)
  Buffer dgh(N * T * G);     // [N, T, 3Hd] gradient w.r.t. gh (the recurrent side; n part scaled by r)
  Buffer dgh_t(N * G);       // [N, 3Hd] this step's dgh, contiguous for the GEMM
  Buffer dh(N * Hd);         // [N, Hd] gradient flowing into the current hidden state
  dh.zero();
  for (index_t t = T - 1; t >= 0; --t) {
    detail::parallel_for(N > 1 && N * Hd > 4096, N, [&](index_t n) {
      const index_t row = n * T + t;
      const real* c = cache + row * 4 * Hd;
      const real* hp = t > 0 ? out + (row - 1) * Hd : (h0 ? h0 + n * Hd : nullptr);
      const real* go = dout + row * Hd;
      real* dhn = dh.data() + n * Hd;
      real* a = dgi.data() + row * G;
      real* b = dgh.data() + row * G;
      real* bt = dgh_t.data() + n * G;
      for (index_t j = 0; j < Hd; ++j) {
        const real r = c[j], z = c[Hd + j], nn = c[2 * Hd + j], ghn = c[3 * Hd + j];
        const real hprev = hp ? hp[j] : real(0);
        const real d = dhn[j] + go[j];
        const real dan = d * (real(1) - z) * (real(1) - nn * nn);  // through n = tanh(·)
        const real dar = dan * ghn * r * (real(1) - r);
        const real daz = d * (hprev - nn) * z * (real(1) - z);
        a[j] = dar;
        a[Hd + j] = daz;
        a[2 * Hd + j] = dan;
        b[j] = bt[j] = dar;
        b[Hd + j] = bt[Hd + j] = daz;
        b[2 * Hd + j] = bt[2 * Hd + j] = dan * r;
        dhn[j] = d * z;  // the direct path h' = … + z ⊙ h
      }
    });
    gemm(false, false, N, Hd, G, dgh_t.data(), w_hh, dh.data(), true);  // dh += dgh_t [N, 3Hd] · W_hh [3Hd, Hd]
  }
  if (dh0)
    for (index_t i = 0; i < N * Hd; ++i) dh0[i] += dh.data()[i];
  // Input side: one GEMM each over all N·T rows.
  linear_backward(dinp, dw_ih, db_ih, dgi.data(), inp, w_ih, N * T, I, G);
  if (dw_hh || db_hh) {
    Buffer hprev(dw_hh ? N * T * Hd : 0);  // [N, T, Hd] the state each step started from
    if (dw_hh)
      for (index_t n = 0; n < N; ++n) {
        real* hp = hprev.data() + n * T * Hd;
        if (h0) std::memcpy(hp, h0 + n * Hd, static_cast<size_t>(Hd) * sizeof(real));
        else std::fill(hp, hp + Hd, real(0));
        if (T > 1) std::memcpy(hp + Hd, out + n * T * Hd, static_cast<size_t>((T - 1) * Hd) * sizeof(real));
      }
    linear_backward(nullptr, dw_hh, db_hh, dgh.data(), hprev.data(), w_hh, N * T, Hd, G);
  }
}

}  // namespace choreo::kernels
