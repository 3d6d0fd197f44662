// Geodesic-distance kernels for quaternion rotations: forward next to backward.
//
// For pred p (normalised to q̂ = (a, b)) and target t = (tw, tv), the relative rotation is
//   (w, v) = conj(q̂) ⊗ t = (a·tw + b·tv,  a·tv − tw·b − b × tv)
// and its angle θ = 2·atan2(|v|, |w|). Using |w| folds the double cover (q and −q are the same
// rotation); atan2 stays well-conditioned near 0 and near π, unlike acos of a dot product.
#include <algorithm>
#include <cmath>
#include <vector>

#include "core/kernels.h"
#include "core/ops_util.h"

namespace choreo::kernels {
namespace {

constexpr index_t kQuatChunk = 2048;  // fixed partial-sum chunk (not per thread)
constexpr double kNormFloor = 1e-12;  // a zero-length pred is treated as this long
// Below this |v| the relative rotation counts as the identity for the gradient: its direction v/|v|
// would only be rounding noise (the angle is ~1e-12 rad), so the gradient through |v| is 0 there.
constexpr double kTinyVec = 1e-12;

inline void cross3(const double* x, const double* y, double* out) {
  out[0] = x[1] * y[2] - x[2] * y[1];
  out[1] = x[2] * y[0] - x[0] * y[2];
  out[2] = x[0] * y[1] - x[1] * y[0];
}

// q̂ = p/|p| and the relative rotation (w, v); returns |p|.
inline double relative(const real* p, const real* t, double* qh, double& w, double* v) {
  const double n = std::max(kNormFloor, std::sqrt(double(p[0]) * p[0] + double(p[1]) * p[1] +
                                                  double(p[2]) * p[2] + double(p[3]) * p[3]));
  for (int j = 0; j < 4; ++j) qh[j] = p[j] / n;
  const double tv[3] = {t[1], t[2], t[3]};
  double bxt[3];
  cross3(qh + 1, tv, bxt);
  w = qh[0] * t[0] + qh[1] * tv[0] + qh[2] * tv[1] + qh[3] * tv[2];
  for (int j = 0; j < 3; ++j) v[j] = qh[0] * tv[j] - t[0] * qh[1 + j] - bxt[j];
  return n;
}

}  // namespace

double geodesic_forward(real* angle, const real* pred, const real* target, index_t Q) {
  const index_t chunks = (Q + kQuatChunk - 1) / kQuatChunk;
  thread_local std::vector<double> partial;  // reused across calls
  partial.assign(static_cast<size_t>(chunks), 0.0);
  double* ps = partial.data();
  detail::parallel_for(chunks > 1, chunks, [&](index_t c) {
    double s = 0;
    for (index_t q = c * kQuatChunk, e = std::min(Q, (c + 1) * kQuatChunk); q < e; ++q) {
      double qh[4], w, v[3];
      relative(pred + 4 * q, target + 4 * q, qh, w, v);
      const double th = 2.0 * std::atan2(std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]), std::abs(w));
      if (angle) angle[q] = static_cast<real>(th);
      s += th;
    }
    ps[c] = s;
  });
  double total = 0;
  for (index_t c = 0; c < chunks; ++c) total += ps[c];
  return total;
}

void geodesic_backward(real* dpred, real* dtarget, real scale, const real* pred, const real* target, index_t Q) {
  detail::parallel_for(Q > 4096, Q, [&](index_t q) {
    const real* p = pred + 4 * q;
    const real* t = target + 4 * q;
    double qh[4], w, v[3];
    const double n = relative(p, t, qh, w, v);
    const double s = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]), c = std::abs(w);
    const double den = s * s + c * c;
    if (den <= 0) return;  // (next quaternion)
    // θ = 2 atan2(s, c): dθ/ds = 2c/den, dθ/dc = −2s/den; ds/dv = v/s (taken as 0 at s = 0, where θ
    // has a kink like |x|; also below kTinyVec), dc/dw = sign(w) (0 at w = 0).
    const double gw = scale * (-2.0 * s / den) * (w > 0 ? 1.0 : (w < 0 ? -1.0 : 0.0));
    double gv[3] = {0, 0, 0};
    if (s > kTinyVec)
      for (int j = 0; j < 3; ++j) gv[j] = scale * (2.0 * c / den) * v[j] / s;
    const double tw = t[0], tv[3] = {t[1], t[2], t[3]};
    if (dpred) {
      // Through (w, v) to q̂ = (a, b): dL/da = gw·tw + gv·tv,  dL/db = gw·tv − tw·gv − tv × gv.
      double tvxgv[3];
      cross3(tv, gv, tvxgv);
      double dq[4];
      dq[0] = gw * tw + gv[0] * tv[0] + gv[1] * tv[1] + gv[2] * tv[2];
      for (int j = 0; j < 3; ++j) dq[1 + j] = gw * tv[j] - tw * gv[j] - tvxgv[j];
      // Through the normalisation: dL/dp = (dq − q̂ (q̂·dq)) / |p|.
      const double dot = qh[0] * dq[0] + qh[1] * dq[1] + qh[2] * dq[2] + qh[3] * dq[3];
      for (int j = 0; j < 4; ++j) dpred[4 * q + j] += static_cast<real>((dq[j] - qh[j] * dot) / n);
    }
    if (dtarget) {
      // dL/dtw = gw·a − gv·b,  dL/dtv = gw·b + a·gv − gv × b.
      double gvxb[3];
      cross3(gv, qh + 1, gvxb);
      dtarget[4 * q] += static_cast<real>(gw * qh[0] - (gv[0] * qh[1] + gv[1] * qh[2] + gv[2] * qh[3]));
      for (int j = 0; j < 3; ++j) dtarget[4 * q + 1 + j] += static_cast<real>(gw * qh[1 + j] + qh[0] * gv[j] - gvxb[j]);
    }
  });
}

}  // namespace choreo::kernels
