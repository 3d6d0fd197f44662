// Reference kernels: the plain, obviously-correct loop version of every fast kernel in kernels.h,
// written straight from the definitions (double accumulators, no blocking, no threads, no im2col).
// Tests and benchmarks validate the fast kernels against these; they are not meant to be fast.
#include <cmath>
#include <vector>

#include "core/kernels.h"

namespace choreo::kernels {

// ---- GEMM, matmul, linear ---------------------------------------------------------------------------

void gemm_ref(bool ta, bool tb, index_t M, index_t Nc, index_t K, const real* A, const real* B, real* C,
              bool accumulate) {
  for (index_t m = 0; m < M; ++m)
    for (index_t j = 0; j < Nc; ++j) {
      double s = accumulate ? C[m * Nc + j] : 0.0;
      for (index_t k = 0; k < K; ++k) s += double(ta ? A[k * M + m] : A[m * K + k]) * (tb ? B[j * K + k] : B[k * Nc + j]);
      C[m * Nc + j] = static_cast<real>(s);
    }
}

void matmul_forward_ref(real* out, const real* a, const real* b, index_t B, index_t M, index_t K, index_t Nc) {
  for (index_t i = 0; i < B; ++i) gemm_ref(false, false, M, Nc, K, a + i * M * K, b + i * K * Nc, out + i * M * Nc, false);
}

void matmul_backward_ref(real* da, real* db, const real* dout, const real* a, const real* b, index_t B, index_t M,
                         index_t K, index_t Nc) {
  for (index_t i = 0; i < B; ++i)
    for (index_t m = 0; m < M; ++m)
      for (index_t k = 0; k < K; ++k)
        for (index_t j = 0; j < Nc; ++j) {
          const real g = dout[(i * M + m) * Nc + j];
          if (da) da[(i * M + m) * K + k] += g * b[(i * K + k) * Nc + j];
          if (db) db[(i * K + k) * Nc + j] += g * a[(i * M + m) * K + k];
        }
}

void linear_forward_ref(real* out, const real* inp, const real* weight, const real* bias, index_t M, index_t I,
                        index_t O) {
  for (index_t m = 0; m < M; ++m)
    for (index_t o = 0; o < O; ++o) {
      double s = bias ? bias[o] : 0.0;
      for (index_t i = 0; i < I; ++i) s += double(inp[m * I + i]) * weight[o * I + i];
      out[m * O + o] = static_cast<real>(s);
    }
}

void linear_backward_ref(real* dinp, real* dweight, real* dbias, const real* dout, const real* inp,
                         const real* weight, index_t M, index_t I, index_t O) {
  for (index_t m = 0; m < M; ++m)
    for (index_t o = 0; o < O; ++o) {
      const real g = dout[m * O + o];
      if (dbias) dbias[o] += g;
      for (index_t i = 0; i < I; ++i) {
        if (dinp) dinp[m * I + i] += g * weight[o * I + i];
        if (dweight) dweight[o * I + i] += g * inp[m * I + i];
      }
    }
}

// ---- convolutions: direct loops over every (output, tap) pair ---------------------------------------

void conv2d_forward_ref(real* out, const real* inp, const real* weight, const real* bias, const ConvGeom& g) {
  for (index_t n = 0; n < g.N; ++n)
    for (index_t co = 0; co < g.Co; ++co)
      for (index_t oh = 0; oh < g.Ho; ++oh)
        for (index_t ow = 0; ow < g.Wo; ++ow) {
          double s = bias ? bias[co] : 0.0;
          for (index_t ci = 0; ci < g.Ci; ++ci)
            for (index_t kh = 0; kh < g.KH; ++kh)
              for (index_t kw = 0; kw < g.KW; ++kw) {
                const index_t ih = oh * g.sh - g.ph + kh * g.dh, iw = ow * g.sw - g.pw + kw * g.dw;
                if (ih < 0 || ih >= g.H || iw < 0 || iw >= g.W) continue;
                s += double(inp[((n * g.Ci + ci) * g.H + ih) * g.W + iw]) *
                     weight[((co * g.Ci + ci) * g.KH + kh) * g.KW + kw];
              }
          out[((n * g.Co + co) * g.Ho + oh) * g.Wo + ow] = static_cast<real>(s);
        }
}

void conv2d_backward_ref(real* dinp, real* dweight, real* dbias, const real* dout, const real* inp,
                         const real* weight, const ConvGeom& g) {
  for (index_t n = 0; n < g.N; ++n)
    for (index_t co = 0; co < g.Co; ++co)
      for (index_t oh = 0; oh < g.Ho; ++oh)
        for (index_t ow = 0; ow < g.Wo; ++ow) {
          const real d = dout[((n * g.Co + co) * g.Ho + oh) * g.Wo + ow];
          if (dbias) dbias[co] += d;
          for (index_t ci = 0; ci < g.Ci; ++ci)
            for (index_t kh = 0; kh < g.KH; ++kh)
              for (index_t kw = 0; kw < g.KW; ++kw) {
                const index_t ih = oh * g.sh - g.ph + kh * g.dh, iw = ow * g.sw - g.pw + kw * g.dw;
                if (ih < 0 || ih >= g.H || iw < 0 || iw >= g.W) continue;
                const index_t xi = ((n * g.Ci + ci) * g.H + ih) * g.W + iw;
                const index_t wi = ((co * g.Ci + ci) * g.KH + kh) * g.KW + kw;
                if (dinp) dinp[xi] += d * weight[wi];
                if (dweight) dweight[wi] += d * inp[xi];
              }
        }
}

void conv1d_forward_ref(real* out, const real* inp, const real* weight, const real* bias, const ConvGeom& g) {
  // Written out on its own in 1-d so that it also checks the H = 1 mapping the fast path relies on.
  const index_t L = g.W, Lo = g.Wo, K = g.KW;
  for (index_t n = 0; n < g.N; ++n)
    for (index_t co = 0; co < g.Co; ++co)
      for (index_t lo = 0; lo < Lo; ++lo) {
        double s = bias ? bias[co] : 0.0;
        for (index_t ci = 0; ci < g.Ci; ++ci)
          for (index_t k = 0; k < K; ++k) {
            const index_t l = lo * g.sw - g.pw + k * g.dw;
            if (l >= 0 && l < L) s += double(inp[(n * g.Ci + ci) * L + l]) * weight[(co * g.Ci + ci) * K + k];
          }
        out[(n * g.Co + co) * Lo + lo] = static_cast<real>(s);
      }
}

void conv1d_backward_ref(real* dinp, real* dweight, real* dbias, const real* dout, const real* inp,
                         const real* weight, const ConvGeom& g) {
  const index_t L = g.W, Lo = g.Wo, K = g.KW;
  for (index_t n = 0; n < g.N; ++n)
    for (index_t co = 0; co < g.Co; ++co)
      for (index_t lo = 0; lo < Lo; ++lo) {
        const real d = dout[(n * g.Co + co) * Lo + lo];
        if (dbias) dbias[co] += d;
        for (index_t ci = 0; ci < g.Ci; ++ci)
          for (index_t k = 0; k < K; ++k) {
            const index_t l = lo * g.sw - g.pw + k * g.dw;
            if (l < 0 || l >= L) continue;
            if (dinp) dinp[(n * g.Ci + ci) * L + l] += d * weight[(co * g.Ci + ci) * K + k];
            if (dweight) dweight[(co * g.Ci + ci) * K + k] += d * inp[(n * g.Ci + ci) * L + l];
          }
      }
}

// Transposed conv by its definition: every input pixel scatters weight·x into the output window it
// touches, out[oh = ih·s − p + kh, ow = iw·s − p + kw].
void conv_transpose2d_forward_ref(real* out, const real* inp, const real* weight, const real* bias,
                                  const ConvGeom& g) {
  std::vector<double> acc(static_cast<size_t>(g.N * g.Co * g.Ho * g.Wo), 0.0);
  for (index_t n = 0; n < g.N; ++n)
    for (index_t co = 0; co < g.Co; ++co)
      for (index_t i = 0; i < g.Ho * g.Wo; ++i) acc[static_cast<size_t>((n * g.Co + co) * g.Ho * g.Wo + i)] = bias ? bias[co] : 0.0;
  for (index_t n = 0; n < g.N; ++n)
    for (index_t ci = 0; ci < g.Ci; ++ci)
      for (index_t ih = 0; ih < g.H; ++ih)
        for (index_t iw = 0; iw < g.W; ++iw) {
          const double x = inp[((n * g.Ci + ci) * g.H + ih) * g.W + iw];
          for (index_t co = 0; co < g.Co; ++co)
            for (index_t kh = 0; kh < g.KH; ++kh)
              for (index_t kw = 0; kw < g.KW; ++kw) {
                const index_t oh = ih * g.sh - g.ph + kh, ow = iw * g.sw - g.pw + kw;
                if (oh < 0 || oh >= g.Ho || ow < 0 || ow >= g.Wo) continue;
                acc[static_cast<size_t>(((n * g.Co + co) * g.Ho + oh) * g.Wo + ow)] +=
                    x * weight[((ci * g.Co + co) * g.KH + kh) * g.KW + kw];
              }
        }
  for (size_t i = 0; i < acc.size(); ++i) out[i] = static_cast<real>(acc[i]);
}

void conv_transpose2d_backward_ref(real* dinp, real* dweight, real* dbias, const real* dout, const real* inp,
                                   const real* weight, const ConvGeom& g) {
  if (dbias)
    for (index_t n = 0; n < g.N; ++n)
      for (index_t co = 0; co < g.Co; ++co)
        for (index_t i = 0; i < g.Ho * g.Wo; ++i) dbias[co] += dout[(n * g.Co + co) * g.Ho * g.Wo + i];
  for (index_t n = 0; n < g.N; ++n)
    for (index_t ci = 0; ci < g.Ci; ++ci)
      for (index_t ih = 0; ih < g.H; ++ih)
        for (index_t iw = 0; iw < g.W; ++iw) {
          const index_t xi = ((n * g.Ci + ci) * g.H + ih) * g.W + iw;
          for (index_t co = 0; co < g.Co; ++co)
            for (index_t kh = 0; kh < g.KH; ++kh)
              for (index_t kw = 0; kw < g.KW; ++kw) {
                const index_t oh = ih * g.sh - g.ph + kh, ow = iw * g.sw - g.pw + kw;
                if (oh < 0 || oh >= g.Ho || ow < 0 || ow >= g.Wo) continue;
                const real d = dout[((n * g.Co + co) * g.Ho + oh) * g.Wo + ow];
                const index_t wi = ((ci * g.Co + co) * g.KH + kh) * g.KW + kw;
                if (dinp) dinp[xi] += d * weight[wi];
                if (dweight) dweight[wi] += d * inp[xi];
              }
        }
}

// ---- max_pool2d ---------------------------------------------------------------------------------

void max_pool2d_forward_ref(real* out, const real* inp, index_t N, index_t C, index_t H, index_t W, int k, int s) {
  const index_t Ho = (H - k) / s + 1, Wo = (W - k) / s + 1;
  for (index_t p = 0; p < N * C; ++p)
    for (index_t oh = 0; oh < Ho; ++oh)
      for (index_t ow = 0; ow < Wo; ++ow) {
        real m = -INFINITY;
        bool nan = false;
        for (int i = 0; i < k; ++i)
          for (int j = 0; j < k; ++j) {
            const real v = inp[(p * H + oh * s + i) * W + ow * s + j];
            nan = nan || std::isnan(v);
            m = std::max(m, v);
          }
        out[(p * Ho + oh) * Wo + ow] = nan ? NAN : m;
      }
}

void max_pool2d_backward_ref(real* dinp, const real* dout, const real* inp, index_t N, index_t C, index_t H,
                             index_t W, int k, int s) {
  const index_t Ho = (H - k) / s + 1, Wo = (W - k) / s + 1;
  for (index_t p = 0; p < N * C; ++p)
    for (index_t oh = 0; oh < Ho; ++oh)
      for (index_t ow = 0; ow < Wo; ++ow) {
        // The first position (row-major in the window) holding the maximum takes the gradient; a NaN
        // is the maximum (the forward gives NaN), so the first NaN takes it if there is one.
        index_t best = -1;
        for (int i = 0; i < k; ++i)
          for (int j = 0; j < k; ++j) {
            const index_t idx = (p * H + oh * s + i) * W + ow * s + j;
            const bool first_nan = std::isnan(inp[idx]) && (best < 0 || !std::isnan(inp[best]));
            if (best < 0 || inp[idx] > inp[best] || first_nan) best = idx;
          }
        dinp[best] += dout[(p * Ho + oh) * Wo + ow];
      }
}

// ---- GRU: one step at a time, dot products written out ------------------------------------------------

namespace {
double sigmoid_ref(double x) { return 1.0 / (1.0 + std::exp(-x)); }
}  // namespace

void gru_forward_ref(real* out, real* cache, const real* inp, const real* h0, const real* w_ih, const real* w_hh,
                     const real* b_ih, const real* b_hh, index_t N, index_t T, index_t I, index_t Hd) {
  std::vector<double> gi(static_cast<size_t>(3 * Hd)), gh(static_cast<size_t>(3 * Hd));
  for (index_t n = 0; n < N; ++n)
    for (index_t t = 0; t < T; ++t) {
      const real* x = inp + (n * T + t) * I;
      const real* h = t > 0 ? out + (n * T + t - 1) * Hd : h0 ? h0 + n * Hd : nullptr;
      for (index_t g = 0; g < 3 * Hd; ++g) {
        double a = b_ih ? b_ih[g] : 0.0, b = b_hh ? b_hh[g] : 0.0;
        for (index_t i = 0; i < I; ++i) a += double(w_ih[g * I + i]) * x[i];
        if (h)
          for (index_t i = 0; i < Hd; ++i) b += double(w_hh[g * Hd + i]) * h[i];
        gi[static_cast<size_t>(g)] = a;
        gh[static_cast<size_t>(g)] = b;
      }
      for (index_t j = 0; j < Hd; ++j) {
        const size_t r_ = static_cast<size_t>(j), z_ = static_cast<size_t>(Hd + j), n_ = static_cast<size_t>(2 * Hd + j);
        const double r = sigmoid_ref(gi[r_] + gh[r_]);
        const double z = sigmoid_ref(gi[z_] + gh[z_]);
        const double nn = std::tanh(gi[n_] + r * gh[n_]);
        const double hp = h ? h[j] : 0.0;
        out[(n * T + t) * Hd + j] = static_cast<real>((1 - z) * nn + z * hp);
        if (cache) {
          real* c = cache + (n * T + t) * 4 * Hd;
          c[j] = static_cast<real>(r);
          c[Hd + j] = static_cast<real>(z);
          c[2 * Hd + j] = static_cast<real>(nn);
          c[3 * Hd + j] = static_cast<real>(gh[n_]);
        }
      }
    }
}

void gru_backward_ref(real* dinp, real* dh0, real* dw_ih, real* dw_hh, real* db_ih, real* db_hh, const real* dout,
                      const real* out, const real* cache, const real* inp, const real* h0, const real* w_ih,
                      const real* w_hh, index_t N, index_t T, index_t I, index_t Hd) {
  std::vector<double> dh(static_cast<size_t>(Hd)), dhp(static_cast<size_t>(Hd)), da(static_cast<size_t>(3 * Hd)),
      db(static_cast<size_t>(3 * Hd));
  for (index_t n = 0; n < N; ++n) {
    std::fill(dh.begin(), dh.end(), 0.0);
    for (index_t t = T - 1; t >= 0; --t) {
      const real* c = cache + (n * T + t) * 4 * Hd;
      const real* h = t > 0 ? out + (n * T + t - 1) * Hd : h0 ? h0 + n * Hd : nullptr;
      const real* x = inp + (n * T + t) * I;
      for (index_t j = 0; j < Hd; ++j) {
        const double r = c[j], z = c[Hd + j], nn = c[2 * Hd + j], ghn = c[3 * Hd + j];
        const double hp = h ? h[j] : 0.0;
        const double d = dh[static_cast<size_t>(j)] + dout[(n * T + t) * Hd + j];
        // h' = (1 − z) n + z h:  ∂/∂n = 1 − z,  ∂/∂z = h − n,  ∂/∂h = z
        const double dn_pre = d * (1 - z) * (1 - nn * nn);
        const double dz_pre = d * (hp - nn) * z * (1 - z);
        const double dr_pre = dn_pre * ghn * r * (1 - r);
        da[static_cast<size_t>(j)] = dr_pre;
        da[static_cast<size_t>(Hd + j)] = dz_pre;
        da[static_cast<size_t>(2 * Hd + j)] = dn_pre;
        db[static_cast<size_t>(j)] = dr_pre;
        db[static_cast<size_t>(Hd + j)] = dz_pre;
        db[static_cast<size_t>(2 * Hd + j)] = dn_pre * r;
        dhp[static_cast<size_t>(j)] = d * z;
      }
      for (index_t g = 0; g < 3 * Hd; ++g) {
        const double a = da[static_cast<size_t>(g)], b = db[static_cast<size_t>(g)];
        if (db_ih) db_ih[g] += static_cast<real>(a);
        if (db_hh) db_hh[g] += static_cast<real>(b);
        for (index_t i = 0; i < I; ++i) {
          if (dw_ih) dw_ih[g * I + i] += static_cast<real>(a * x[i]);
          if (dinp) dinp[(n * T + t) * I + i] += static_cast<real>(a * w_ih[g * I + i]);
        }
        for (index_t i = 0; i < Hd; ++i) {
          if (dw_hh && h) dw_hh[g * Hd + i] += static_cast<real>(b * h[i]);
          dhp[static_cast<size_t>(i)] += b * w_hh[g * Hd + i];
        }
      }
      dh = dhp;
    }
    if (dh0)
      for (index_t j = 0; j < Hd; ++j) dh0[n * Hd + j] += static_cast<real>(dh[static_cast<size_t>(j)]);
  }
}

// ---- geodesic: Hamilton products spelled out; the gradient by linearity of the product ---------------

namespace {
// (a ⊗ b) for quaternions (w, x, y, z).
void hamilton(const double* a, const double* b, double* o) {
  o[0] = a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3];
  o[1] = a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2];
  o[2] = a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1];
  o[3] = a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0];
}
void normalized_conj(const real* p, double* qc, double& norm) {
  norm = std::sqrt(double(p[0]) * p[0] + double(p[1]) * p[1] + double(p[2]) * p[2] + double(p[3]) * p[3]);
  if (norm < 1e-12) norm = 1e-12;
  qc[0] = p[0] / norm;
  for (int j = 1; j < 4; ++j) qc[j] = -p[j] / norm;
}
double angle_of(const double* r) {
  return 2.0 * std::atan2(std::sqrt(r[1] * r[1] + r[2] * r[2] + r[3] * r[3]), std::abs(r[0]));
}
}  // namespace

double geodesic_forward_ref(real* angle, const real* pred, const real* target, index_t Q) {
  double total = 0;
  for (index_t q = 0; q < Q; ++q) {
    double qc[4], t[4], r[4], norm;
    normalized_conj(pred + 4 * q, qc, norm);
    for (int j = 0; j < 4; ++j) t[j] = target[4 * q + j];
    hamilton(qc, t, r);
    const double th = angle_of(r);
    if (angle) angle[q] = static_cast<real>(th);
    total += th;
  }
  return total;
}

void geodesic_backward_ref(real* dpred, real* dtarget, real scale, const real* pred, const real* target, index_t Q) {
  for (index_t q = 0; q < Q; ++q) {
    double qc[4], t[4], r[4], norm;
    normalized_conj(pred + 4 * q, qc, norm);
    for (int j = 0; j < 4; ++j) t[j] = target[4 * q + j];
    hamilton(qc, t, r);
    // dθ/dr for θ = 2 atan2(|v|, |w|): w-part −2|v| sign(w)/|r|², v-part 2|w| v/(|v| |r|²) (0 at |v| <= kGeodesicTinyVec).
    const double s = std::sqrt(r[1] * r[1] + r[2] * r[2] + r[3] * r[3]), c = std::abs(r[0]), den = s * s + c * c;
    if (den <= 0) continue;
    double dr[4];
    dr[0] = -2.0 * s / den * (r[0] > 0 ? 1.0 : r[0] < 0 ? -1.0 : 0.0);
    for (int j = 1; j < 4; ++j) dr[j] = s > kGeodesicTinyVec ? 2.0 * c / den * r[j] / s : 0.0;  // as the fast kernel
    // r = conj(q̂) ⊗ t is bilinear: ∂r/∂t_j = conj(q̂) ⊗ e_j and ∂r/∂conj(q̂)_j = e_j ⊗ t.
    double dqc[4], dt[4];
    for (int j = 0; j < 4; ++j) {
      double e[4] = {0, 0, 0, 0}, col[4];
      e[j] = 1;
      hamilton(qc, e, col);
      dt[j] = dr[0] * col[0] + dr[1] * col[1] + dr[2] * col[2] + dr[3] * col[3];
      hamilton(e, t, col);
      dqc[j] = dr[0] * col[0] + dr[1] * col[1] + dr[2] * col[2] + dr[3] * col[3];
    }
    if (dtarget)
      for (int j = 0; j < 4; ++j) dtarget[4 * q + j] += static_cast<real>(scale * dt[j]);
    if (dpred) {
      // conj(q̂) = (q̂0, −q̂1..3), q̂ = p/|p|: ∂q̂_i/∂p_j = (δ_ij − q̂_i q̂_j)/|p|.
      double qh[4] = {qc[0], -qc[1], -qc[2], -qc[3]}, dq[4] = {dqc[0], -dqc[1], -dqc[2], -dqc[3]};
      for (int j = 0; j < 4; ++j) {
        double s2 = 0;
        for (int i = 0; i < 4; ++i) s2 += dq[i] * ((i == j ? 1.0 : 0.0) - qh[i] * qh[j]) / norm;
        dpred[4 * q + j] += static_cast<real>(scale * s2);
      }
    }
  }
}

}  // namespace choreo::kernels
