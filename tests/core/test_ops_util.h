// Small helpers shared by the float-build op tests (tests/core/test_op*.cpp).
#pragma once
#include <algorithm>
#include <cmath>
#include <functional>
#include <vector>

#include "core/rng.h"
#include "core/tensor.h"
#ifdef _OPENMP
#include <omp.h>
#endif

namespace choreo::test {

inline std::vector<real> randn_vec(index_t n, Generator& g, real scale = 1) {
  Tensor t = Tensor::empty({n});
  fill_normal(t, 0, scale, g);
  return t.to_vector();
}

inline Tensor randn_t(const Shape& s, Generator& g, real scale = 1, bool requires_grad = false) {
  Tensor t = Tensor::empty(s, requires_grad);
  fill_normal(t, 0, scale, g);
  return t;
}

// max |a − b| relative to max |b| (with a floor of 1e-30 so all-zero references still compare).
inline double rel_err(const std::vector<real>& a, const std::vector<real>& b) {
  if (a.size() != b.size()) return INFINITY;
  double d = 0, m = 1e-30;
  for (size_t i = 0; i < a.size(); ++i) {
    if (!std::isfinite(a[i])) return INFINITY;
    d = std::max(d, std::abs(double(a[i]) - b[i]));
    m = std::max(m, std::abs(double(b[i])));
  }
  return d / m;
}

// Runs f at the given OpenMP thread count (a no-op without OpenMP), restoring the previous count.
template <class F>
auto with_threads(int n, F&& f) {
#ifdef _OPENMP
  const int prev = omp_get_max_threads();
  omp_set_num_threads(n);
  auto r = f();
  omp_set_num_threads(prev);
  return r;
#else
  (void)n;
  return f();
#endif
}

}  // namespace choreo::test
