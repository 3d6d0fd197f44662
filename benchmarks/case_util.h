// Small helpers shared by the benchmark case files: seeded random tensors and a relative-error
// comparison that names what differs (the validate step of every case).
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "core/rng.h"
#include "core/tensor.h"

namespace choreo::bench {

// A tensor of N(0, std) values drawn from `gen`.
inline Tensor randn(const Shape& s, Generator& gen, real stddev = 1) {
  Tensor t = Tensor::empty(s);
  fill_normal(t, 0, stddev, gen);
  return t;
}

// "" if max |got − want| ≤ tol · max(1, max |want|) over n values, else a one-line description.
inline std::string compare(const char* what, const real* got, const real* want, index_t n, double tol) {
  double scale = 1, worst = 0;
  index_t at = 0;
  for (index_t i = 0; i < n; ++i) scale = std::max(scale, std::abs(double(want[i])));
  for (index_t i = 0; i < n; ++i) {
    const double d = std::abs(double(got[i]) - double(want[i]));
    if (!(d <= worst)) worst = d, at = i;  // NaN-safe: a NaN difference is always the worst
  }
  if (worst <= tol * scale) return "";
  char buf[200];
  std::snprintf(buf, sizeof buf, "%s: max |diff| %.3g at %lld (got %.6g, want %.6g; scale %.3g, tol %.1g)", what, worst,
                static_cast<long long>(at), double(got[at]), double(want[at]), scale, tol);
  return buf;
}

// Joins two validation messages (either may be empty).
inline std::string both(const std::string& a, const std::string& b) {
  if (a.empty()) return b;
  if (b.empty()) return a;
  return a + "; " + b;
}

inline void zero(Tensor& t) { std::fill(t.data(), t.data() + t.numel(), real(0)); }

}  // namespace choreo::bench
