// Vectorisable float exp (of a non-positive argument), sigmoid, tanh and atan2 (of non-negative
// arguments), for the hot loops: the GRU gates, the elementwise ops, the geodesic loss.
//
// Why not libm: expf, tanhf and atan2f are scalar calls, so a loop that uses them is never turned
// into vector code — in the GRU forward they were 45 % of the time. These are branch-free (every
// `?:` selects between two values already computed), so a loop over them vectorises. They are pure
// functions of their argument: the same bits on every thread and at every thread count.
//
// Accuracy (tests/core/test_fastmath.cpp checks it over dense grids against double-precision libm):
// a few float ulps. The polynomial coefficients were fitted by this project (iteratively reweighted
// least squares for the minimax relative error); their error before rounding is given with each.
// The double build (the finite-difference gradient checks) uses libm instead.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <type_traits>

#include "core/tensor.h"

namespace choreo::fast {
namespace detail {
inline std::uint32_t bits_of(float x) {
  std::uint32_t i;
  std::memcpy(&i, &x, sizeof i);
  return i;
}
inline float float_of(std::uint32_t i) {
  float x;
  std::memcpy(&x, &i, sizeof x);
  return x;
}
}  // namespace detail

// exp(y) for y <= 0 (y below −87.3 is taken as −87.3: the result stays a normal float, ≈ 1.2e-38,
// where libm would go subnormal). y = k·ln 2 + r with |r| <= ln 2 / 2 (Cody–Waite: ln 2 split in a
// short high part and a low part, so k·ln2_hi is exact); exp(r) = 1 + r + r²·Q(r), Q of degree 4,
// relative error 3e-9; 2^k is built in the exponent bits. k comes out of the float rounding trick
// (add 1.5·2²³), never a float→int conversion, so a NaN argument gives NaN, not undefined behaviour.
inline float exp_nonpos_f(float y) {
  y = std::max(y, -87.3f);  // NaN passes through
  constexpr float kMagic = 12582912.0f;  // 1.5·2²³: adding it rounds to an integer in the low bits
  const float t = y * 1.44269504f + kMagic;
  const std::uint32_t k = detail::bits_of(t) - detail::bits_of(kMagic);  // k mod 2³², as unsigned: no overflow
  const float kf = t - kMagic;
  const float r = (y - kf * 0.693359375f) - kf * -2.12194440e-4f;
  const float q = 0.49999993f + r * (0.16666521f + r * (0.041668387f + r * (0.0083687098f + r * 0.0013814613f)));
  const float p = 1.0f + r + r * r * q;
  return p * detail::float_of((k + 127u) << 23);
}

// σ(x) = 1/(1 + e^−x), from e = exp(−|x|) so nothing overflows: 1/(1+e) for x >= 0, e/(1+e) below.
inline real sigmoid(real x) {
  if constexpr (std::is_same_v<real, double>) {
    const double e = std::exp(-std::abs(x));
    return x >= 0 ? 1.0 / (1.0 + e) : e / (1.0 + e);
  } else {
    const float e = exp_nonpos_f(-std::abs(x));
    const float s = 1.0f / (1.0f + e);
    return x >= 0.0f ? s : e * s;
  }
}

// tanh(x): for |x| < 0.55 the odd polynomial |x| + |x|³·P(x²), P of degree 5, relative error 1e-9
// (there (1 − e)/(1 + e) would cancel); above, (1 − e)/(1 + e) with e = exp(−2|x|) <= 0.33. The
// sign is copied back.
inline real tanh(real x) {
  if constexpr (std::is_same_v<real, double>) {
    return std::tanh(x);
  } else {
    const float ax = std::abs(x), z = ax * ax;
    const float p = -0.33333318f + z * (0.13332586f + z * (-0.053852307f + z * (0.021071670f + z * -0.0062742269f)));
    const float small = ax + ax * z * p;
    const float e = exp_nonpos_f(-2.0f * ax);
    const float large = (1.0f - e) / (1.0f + e);
    return std::copysign(ax < 0.55f ? small : large, x);
  }
}

// atan2(y, x) for y, x >= 0, in [0, π/2]. The ratio r = min/max in [0, 1] is reduced to |u| <=
// tan(π/8) by atan(r) = π/4 + atan((r − 1)/(r + 1)); atan(u) = u + u·z·P(z), z = u², P of degree 3,
// relative error 2.1e-8; then atan2 = π/2 − atan(x/y) where y > x.
inline real atan2_nonneg(real y, real x) {
  if constexpr (std::is_same_v<real, double>) {
    return std::atan2(y, x);
  } else {
    const float hi = std::max(y, x), lo = std::min(y, x);
    const float r = hi > 0.0f ? lo / hi : 0.0f;
    const bool big = r > 0.41421356f;  // tan(π/8)
    const float u = big ? (r - 1.0f) / (r + 1.0f) : r;
    const float z = u * u;
    const float p = -0.33332955f + z * (0.19977926f + z * (-0.13879850f + z * 0.080603078f));
    const float at = u + u * z * p + (big ? 0.78539816f : 0.0f);
    return y > x ? 1.57079633f - at : at;
  }
}

}  // namespace choreo::fast
