// The LSTM's plain reference kernels: one sample and one step at a time, dot products written out,
// double accumulation. What kernels_lstm.cpp computes, spelled out (the equations are at its top); the
// kernel tests hold the fast kernels to these.
#include <cmath>
#include <vector>

#include "core/kernels.h"

namespace choreo::kernels {
namespace {
double sigmoid_d(double x) { return 1.0 / (1.0 + std::exp(-x)); }
}  // namespace

void lstm_forward_ref(real* out, real* cache, const real* inp, const real* h0, const real* c0, const real* w_ih,
                      const real* w_hh, const real* b_ih, const real* b_hh, const real* peep, index_t N, index_t T,
                      index_t I, index_t Hd, bool reverse, real* c_last) {
  const size_t G = static_cast<size_t>(4 * Hd);
  std::vector<double> a(G), h(static_cast<size_t>(Hd)), c(static_cast<size_t>(Hd));
  for (index_t n = 0; n < N; ++n) {
    for (index_t j = 0; j < Hd; ++j) {
      h[static_cast<size_t>(j)] = h0 ? h0[n * Hd + j] : 0.0;
      c[static_cast<size_t>(j)] = c0 ? c0[n * Hd + j] : 0.0;
    }
    for (index_t s = 0; s < T; ++s) {
      const index_t t = reverse ? T - 1 - s : s;
      const real* x = inp + (n * T + t) * I;
      for (size_t g = 0; g < G; ++g) {
        double v = (b_ih ? b_ih[g] : 0.0) + (b_hh ? b_hh[g] : 0.0);
        for (index_t i = 0; i < I; ++i) v += double(w_ih[static_cast<index_t>(g) * I + i]) * x[i];
        for (index_t i = 0; i < Hd; ++i) v += double(w_hh[static_cast<index_t>(g) * Hd + i]) * h[static_cast<size_t>(i)];
        a[g] = v;
      }
      for (index_t j = 0; j < Hd; ++j) {
        const size_t u = static_cast<size_t>(j), H = static_cast<size_t>(Hd);
        const double cp = c[u];
        const double ig = sigmoid_d(a[u] + (peep ? peep[u] * cp : 0.0));
        const double fg = sigmoid_d(a[H + u] + (peep ? peep[H + u] * cp : 0.0));
        const double gg = std::tanh(a[2 * H + u]);
        const double cn = fg * cp + ig * gg;
        const double og = sigmoid_d(a[3 * H + u] + (peep ? peep[2 * H + u] * cn : 0.0));
        c[u] = cn;
        h[u] = og * std::tanh(cn);
        out[(n * T + t) * Hd + j] = static_cast<real>(h[u]);
        if (cache) {
          real* k = cache + (n * T + t) * 5 * Hd;
          k[j] = static_cast<real>(ig);
          k[Hd + j] = static_cast<real>(fg);
          k[2 * Hd + j] = static_cast<real>(gg);
          k[3 * Hd + j] = static_cast<real>(og);
          k[4 * Hd + j] = static_cast<real>(cn);
        }
      }
    }
    if (c_last)
      for (index_t j = 0; j < Hd; ++j) c_last[n * Hd + j] = static_cast<real>(c[static_cast<size_t>(j)]);
  }
}

void lstm_backward_ref(real* dinp, real* dh0, real* dc0, real* dw_ih, real* dw_hh, real* db_ih, real* db_hh,
                       real* dpeep, const real* dout, const real* out, const real* cache, const real* inp,
                       const real* h0, const real* c0, const real* w_ih, const real* w_hh, const real* peep,
                       index_t N, index_t T, index_t I, index_t Hd, bool reverse) {
  const size_t H = static_cast<size_t>(Hd);
  std::vector<double> dh(H), dc(H), dhp(H), da(4 * H);
  for (index_t n = 0; n < N; ++n) {
    std::fill(dh.begin(), dh.end(), 0.0);
    std::fill(dc.begin(), dc.end(), 0.0);
    for (index_t s = T - 1; s >= 0; --s) {
      const index_t t = reverse ? T - 1 - s : s;
      const index_t tp = s == 0 ? -1 : reverse ? t + 1 : t - 1;
      const real* k = cache + (n * T + t) * 5 * Hd;
      const real* cprev = tp >= 0 ? cache + (n * T + tp) * 5 * Hd + 4 * Hd : c0 ? c0 + n * Hd : nullptr;
      const real* hprev = tp >= 0 ? out + (n * T + tp) * Hd : h0 ? h0 + n * Hd : nullptr;
      const real* x = inp + (n * T + t) * I;
      for (size_t j = 0; j < H; ++j) {
        const double ig = k[j], fg = k[H + j], gg = k[2 * H + j], og = k[3 * H + j], cn = k[4 * H + j];
        const double cp = cprev ? cprev[j] : 0.0;
        const double d = dh[j] + dout[(n * T + t) * Hd + static_cast<index_t>(j)];
        const double tc = std::tanh(cn);
        // h' = o tanh(c'): ∂/∂o = tanh(c'), ∂/∂c' = o (1 − tanh²); o also sees c' through p_o.
        const double dao = d * tc * og * (1 - og);
        const double dct = dc[j] + d * og * (1 - tc * tc) + (peep ? dao * peep[2 * H + j] : 0.0);
        // c' = f c + i g
        const double dai = dct * gg * ig * (1 - ig), daf = dct * cp * fg * (1 - fg), dag = dct * ig * (1 - gg * gg);
        dc[j] = dct * fg + (peep ? dai * peep[j] + daf * peep[H + j] : 0.0);
        da[j] = dai, da[H + j] = daf, da[2 * H + j] = dag, da[3 * H + j] = dao;
        if (dpeep) {
          dpeep[j] += static_cast<real>(dai * cp);
          dpeep[H + j] += static_cast<real>(daf * cp);
          dpeep[2 * H + j] += static_cast<real>(dao * cn);
        }
      }
      std::fill(dhp.begin(), dhp.end(), 0.0);
      for (index_t g = 0; g < 4 * Hd; ++g) {
        const double v = da[static_cast<size_t>(g)];
        if (db_ih) db_ih[g] += static_cast<real>(v);
        if (db_hh) db_hh[g] += static_cast<real>(v);
        for (index_t i = 0; i < I; ++i) {
          if (dw_ih) dw_ih[g * I + i] += static_cast<real>(v * x[i]);
          if (dinp) dinp[(n * T + t) * I + i] += static_cast<real>(v * w_ih[g * I + i]);
        }
        for (index_t i = 0; i < Hd; ++i) {
          if (dw_hh && hprev) dw_hh[g * Hd + i] += static_cast<real>(v * hprev[i]);
          dhp[static_cast<size_t>(i)] += v * w_hh[g * Hd + i];
        }
      }
      dh = dhp;
    }
    for (size_t j = 0; j < H; ++j) {
      if (dh0) dh0[n * Hd + static_cast<index_t>(j)] += static_cast<real>(dh[j]);
      if (dc0) dc0[n * Hd + static_cast<index_t>(j)] += static_cast<real>(dc[j]);
    }
  }
}

}  // namespace choreo::kernels
