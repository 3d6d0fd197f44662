// Geodesic-distance kernels for quaternion rotations: forward next to backward.
//
// Dims: Q quaternions, each (w, x, y, z); L = kLanes quaternions handled together.
// For pred p (normalised to q̂ = (a, b)) and target t = (tw, tv), the relative rotation is
//   (w, v) = conj(q̂) ⊗ t = (a·tw + b·tv,  a·tv − tw·b − b × tv)
// and its angle θ = 2·atan2(|v|, |w|). Using |w| folds the double cover (q and −q are the same
// rotation); atan2 stays well-conditioned near 0 and near π, unlike acos of a dot product.
//
// Why lanes: a quaternion is 4 numbers, too few for a vector register, so L quaternions are
// de-interleaved into structure-of-arrays form (one array per component) and every step below is a
// plain loop over the L lanes that the compiler turns into vector instructions. The arithmetic is in
// `real` (float in the shipped build, as PyTorch's); only the loss sum is accumulated in double.
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "core/fastmath.h"
#include "core/kernels.h"
#include "core/ops_util.h"

namespace choreo::kernels {
namespace {

constexpr int kLanes = 16;             // one AVX-512 register of floats
constexpr index_t kQuatChunk = 2048;   // fixed work/partial-sum chunk (a multiple of kLanes, not per thread)
constexpr real kNormFloor = real(1e-12);  // a zero-length pred is treated as this long
constexpr real kTiny = static_cast<real>(kGeodesicTinyVec);

// L quaternion pairs in structure-of-arrays form, and their relative rotation.
struct Lanes {
  real a[kLanes], b0[kLanes], b1[kLanes], b2[kLanes];    // q̂ = p/|p|
  real tw[kLanes], t0[kLanes], t1[kLanes], t2[kLanes];   // target
  real inv_norm[kLanes];                                  // 1/|p|
  real w[kLanes], v0[kLanes], v1[kLanes], v2[kLanes];    // (w, v) = conj(q̂) ⊗ t
  real s[kLanes], c[kLanes];                              // |v|, |w|

  // Loads quaternions q0 .. q0+n−1 (n <= L); the unused lanes get p = t = identity (angle 0).
  void load(const real* pred, const real* target, index_t q0, int n) {
    const real* p = pred + 4 * q0;
    const real* t = target + 4 * q0;
    if (n == kLanes) {
      for (int l = 0; l < kLanes; ++l) {
        a[l] = p[4 * l];  b0[l] = p[4 * l + 1];  b1[l] = p[4 * l + 2];  b2[l] = p[4 * l + 3];
        tw[l] = t[4 * l]; t0[l] = t[4 * l + 1]; t1[l] = t[4 * l + 2]; t2[l] = t[4 * l + 3];
      }
    } else {
      for (int l = 0; l < kLanes; ++l) {
        const bool in = l < n;
        a[l] = in ? p[4 * l] : 1;       b0[l] = in ? p[4 * l + 1] : 0;
        b1[l] = in ? p[4 * l + 2] : 0;  b2[l] = in ? p[4 * l + 3] : 0;
        tw[l] = in ? t[4 * l] : 1;      t0[l] = in ? t[4 * l + 1] : 0;
        t1[l] = in ? t[4 * l + 2] : 0;  t2[l] = in ? t[4 * l + 3] : 0;
      }
    }
    for (int l = 0; l < kLanes; ++l) {
      const real n2 = a[l] * a[l] + b0[l] * b0[l] + b1[l] * b1[l] + b2[l] * b2[l];
      const real inv = real(1) / std::max(kNormFloor, std::sqrt(n2));
      inv_norm[l] = inv;
      a[l] *= inv; b0[l] *= inv; b1[l] *= inv; b2[l] *= inv;
      // w = a·tw + b·tv;  v = a·tv − tw·b − b × tv
      w[l] = a[l] * tw[l] + b0[l] * t0[l] + b1[l] * t1[l] + b2[l] * t2[l];
      v0[l] = a[l] * t0[l] - tw[l] * b0[l] - (b1[l] * t2[l] - b2[l] * t1[l]);
      v1[l] = a[l] * t1[l] - tw[l] * b1[l] - (b2[l] * t0[l] - b0[l] * t2[l]);
      v2[l] = a[l] * t2[l] - tw[l] * b2[l] - (b0[l] * t1[l] - b1[l] * t0[l]);
      s[l] = std::sqrt(v0[l] * v0[l] + v1[l] * v1[l] + v2[l] * v2[l]);
      c[l] = std::abs(w[l]);
    }
  }
};

// Calls body(q0, n) for each block of n <= L quaternions starting at q0, chunks split over threads.
template <class Body>
void for_blocks(index_t Q, Body&& body) {
  const index_t chunks = (Q + kQuatChunk - 1) / kQuatChunk;
  detail::parallel_for(chunks > 1, chunks, [&](index_t ch) {
    for (index_t q0 = ch * kQuatChunk, e = std::min(Q, (ch + 1) * kQuatChunk); q0 < e; q0 += kLanes)
      body(q0, static_cast<int>(std::min<index_t>(kLanes, e - q0)));
  });
}

}  // namespace

double geodesic_forward(real* angle, const real* pred, const real* target, index_t Q) {
  // One partial sum per chunk, kept lane by lane and summed in a fixed order: the total does not
  // depend on the thread count. (Padding lanes hold the identity, angle 0.)
  const index_t chunks = (Q + kQuatChunk - 1) / kQuatChunk;
  thread_local std::vector<double> partial;  // [chunks], reused across calls
  partial.assign(static_cast<size_t>(chunks), 0.0);
  double* ps = partial.data();
  detail::parallel_for(chunks > 1, chunks, [&](index_t ch) {
    double acc[kLanes] = {};
    for (index_t q0 = ch * kQuatChunk, e = std::min(Q, (ch + 1) * kQuatChunk); q0 < e; q0 += kLanes) {
      const int n = static_cast<int>(std::min<index_t>(kLanes, e - q0));
      Lanes g;
      g.load(pred, target, q0, n);
      real th[kLanes];
      for (int l = 0; l < kLanes; ++l) th[l] = 2 * fast::atan2_nonneg(g.s[l], g.c[l]);
      for (int l = 0; l < kLanes; ++l) acc[l] += th[l];
      if (angle)
        for (int l = 0; l < n; ++l) angle[q0 + l] = th[l];
    }
    double s = 0;
    for (int l = 0; l < kLanes; ++l) s += acc[l];
    ps[ch] = s;
  });
  double total = 0;
  for (index_t c = 0; c < chunks; ++c) total += ps[c];
  return total;
}

void geodesic_backward(real* dpred, real* dtarget, real scale, const real* pred, const real* target, index_t Q) {
  for_blocks(Q, [&](index_t q0, int n) {
    Lanes g;
    g.load(pred, target, q0, n);
    real gw[kLanes], g0[kLanes], g1[kLanes], g2[kLanes];  // dL/dw, dL/dv
    for (int l = 0; l < kLanes; ++l) {
      // θ = 2 atan2(s, c): dθ/ds = 2c/den, dθ/dc = −2s/den, den = s² + c²; ds/dv = v/s (taken as 0 at
      // s <= kTiny, where θ has a kink like |x| and v's direction is rounding noise); dc/dw = sign(w).
      // Written branch-free (each select picks between two finite values) so the loop vectorises: at
      // den = 0 we have s = 0, so whatever k is, gw and gv are 0.
      const real s = g.s[l], c = g.c[l], den = s * s + c * c;
      const real k = scale * 2 / std::max(den, std::numeric_limits<real>::min());
      const real sgn = static_cast<real>((g.w[l] > 0) - (g.w[l] < 0));
      gw[l] = -k * s * sgn;
      const real kv_any = k * c / std::max(s, kTiny);
      const real kv = s > kTiny ? kv_any : real(0);
      g0[l] = kv * g.v0[l]; g1[l] = kv * g.v1[l]; g2[l] = kv * g.v2[l];
    }
    if (dpred) {
      real d[4][kLanes];
      for (int l = 0; l < kLanes; ++l) {
        const real tw = g.tw[l], t0 = g.t0[l], t1 = g.t1[l], t2 = g.t2[l];
        // Through (w, v) to q̂ = (a, b): dL/da = gw·tw + gv·tv,  dL/db = gw·tv − tw·gv − tv × gv.
        const real da = gw[l] * tw + g0[l] * t0 + g1[l] * t1 + g2[l] * t2;
        const real db0 = gw[l] * t0 - tw * g0[l] - (t1 * g2[l] - t2 * g1[l]);
        const real db1 = gw[l] * t1 - tw * g1[l] - (t2 * g0[l] - t0 * g2[l]);
        const real db2 = gw[l] * t2 - tw * g2[l] - (t0 * g1[l] - t1 * g0[l]);
        // Through the normalisation: dL/dp = (dq − q̂ (q̂·dq)) / |p|.
        const real dot = g.a[l] * da + g.b0[l] * db0 + g.b1[l] * db1 + g.b2[l] * db2;
        const real inv = g.inv_norm[l];
        d[0][l] = (da - g.a[l] * dot) * inv;
        d[1][l] = (db0 - g.b0[l] * dot) * inv;
        d[2][l] = (db1 - g.b1[l] * dot) * inv;
        d[3][l] = (db2 - g.b2[l] * dot) * inv;
      }
      real* o = dpred + 4 * q0;
      for (int l = 0; l < n; ++l)
        for (int j = 0; j < 4; ++j) o[4 * l + j] += d[j][l];
    }
    if (dtarget) {
      real d[4][kLanes];
      for (int l = 0; l < kLanes; ++l) {
        const real a = g.a[l], b0 = g.b0[l], b1 = g.b1[l], b2 = g.b2[l];
        // dL/dtw = gw·a − gv·b,  dL/dtv = gw·b + a·gv − gv × b.
        d[0][l] = gw[l] * a - (g0[l] * b0 + g1[l] * b1 + g2[l] * b2);
        d[1][l] = gw[l] * b0 + a * g0[l] - (g1[l] * b2 - g2[l] * b1);
        d[2][l] = gw[l] * b1 + a * g1[l] - (g2[l] * b0 - g0[l] * b2);
        d[3][l] = gw[l] * b2 + a * g2[l] - (g0[l] * b1 - g1[l] * b0);
      }
      real* o = dtarget + 4 * q0;
      for (int l = 0; l < n; ++l)
        for (int j = 0; j < 4; ++j) o[4 * l + j] += d[j][l];
    }
  });
}

}  // namespace choreo::kernels
