// Reductions (sum, mean) and normalisations (softmax, log_softmax), forward next to backward.
// A reduction over one dim views the tensor as [outer, D, inner]; each output element is summed by
// one thread in ascending-d order, and the full sum goes through fixed-size chunk partials reduced in
// chunk order, so every result is the same at any thread count.
#include <algorithm>
#include <cmath>
#include <vector>

#include "core/autograd.h"
#include "core/ops.h"
#include "core/ops_util.h"

namespace choreo {
namespace {

using detail::dims_product;
using detail::kParallelMin;
using detail::normalize_dim;

constexpr index_t kSumChunk = 4096;  // partial-sum chunk of the all-elements sum (fixed, not per thread)

double sum_all(const real* x, index_t n) {
  const index_t chunks = (n + kSumChunk - 1) / kSumChunk;
  if (chunks <= 1) {
    double s = 0;
    for (index_t i = 0; i < n; ++i) s += x[i];
    return s;
  }
  Tensor partial = Tensor::empty({chunks});  // from the caching allocator
  real* p = partial.data();
  detail::parallel_for(n > kParallelMin, chunks, [&](index_t c) {
    double s = 0;
    for (index_t i = c * kSumChunk, e = std::min(n, (c + 1) * kSumChunk); i < e; ++i) s += x[i];
    p[c] = static_cast<real>(s);
  });
  double s = 0;
  for (index_t c = 0; c < chunks; ++c) s += p[c];
  return s;
}

Tensor reduce_all(const char* name, const Tensor& a, bool mean) {
  const index_t n = a.numel();
  const double s = sum_all(a.data(), n);
  const real scale = mean ? real(1) / static_cast<real>(n > 0 ? n : 1) : real(1);
  Tensor out = Tensor::scalar(static_cast<real>(s * scale));
  // Saves nothing but the input handle: d(sum)/dx = 1 (1/n for mean) everywhere.
  return record(out, name, {a}, [a, scale](TensorImpl& o) {
    real* ga = grad_of(a);
    if (!ga) return;
    const real g = o.grad.data()[0] * scale;
    const index_t n = a.numel();
    detail::parallel_for(n > kParallelMin, n, [&](index_t i) { ga[i] += g; });
  });
}

Tensor reduce_dim(const char* name, const Tensor& a, int dim, bool keepdim, bool mean) {
  const Shape& s = a.shape();
  const int d = normalize_dim(name, dim, s);
  const index_t outer = dims_product(s, 0, d), D = s[d], inner = dims_product(s, d + 1, s.ndim);
  Shape od;  // s without dim d (or with it set to 1), built in place
  for (int i = 0; i < s.ndim; ++i)
    if (i != d) od.d[static_cast<size_t>(od.ndim++)] = s[i];
    else if (keepdim) od.d[static_cast<size_t>(od.ndim++)] = 1;
  Tensor out = Tensor::zeros(od);
  const real scale = mean ? real(1) / static_cast<real>(D > 0 ? D : 1) : real(1);
  const real* x = a.data();
  real* y = out.data();
  detail::parallel_for(outer > 1 && a.numel() > kParallelMin, outer, [&](index_t o) {
    real* yo = y + o * inner;
    for (index_t k = 0; k < D; ++k) {
      const real* xk = x + (o * D + k) * inner;
      for (index_t i = 0; i < inner; ++i) yo[i] += xk[i];
    }
    for (index_t i = 0; i < inner; ++i) yo[i] *= scale;
  });
  // Saves the geometry only: each input element's gradient is its output's gradient (· 1/D).
  return record(out, name, {a}, [a, outer, D, inner, scale](TensorImpl& o) {
    real* ga = grad_of(a);
    if (!ga) return;
    const real* go = o.grad.data();
    detail::parallel_for(outer > 1 && outer * D * inner > kParallelMin, outer, [&](index_t oo) {
      for (index_t k = 0; k < D; ++k)
        for (index_t i = 0; i < inner; ++i) ga[(oo * D + k) * inner + i] += go[oo * inner + i] * scale;
    });
  });
}

// Softmax family over dim d of [outer, D, inner]; `log` selects log_softmax.
Tensor softmax_impl(const char* name, const Tensor& a, int dim, bool log) {
  const Shape& s = a.shape();
  const int d = normalize_dim(name, dim, s);
  const index_t outer = dims_product(s, 0, d), D = s[d], inner = dims_product(s, d + 1, s.ndim);
  Tensor out = Tensor::empty(s);
  const real* x = a.data();
  real* y = out.data();
  detail::parallel_for(outer > 1 && a.numel() > kParallelMin, outer, [&](index_t o) {
    for (index_t i = 0; i < inner; ++i) {
      const real* xo = x + o * D * inner + i;
      real* yo = y + o * D * inner + i;
      real mx = -INFINITY;
      for (index_t k = 0; k < D; ++k) mx = std::max(mx, xo[k * inner]);
      real z = 0;
      for (index_t k = 0; k < D; ++k) z += std::exp(xo[k * inner] - mx);
      if (log) {
        const real lz = mx + std::log(z);
        for (index_t k = 0; k < D; ++k) yo[k * inner] = xo[k * inner] - lz;
      } else {
        for (index_t k = 0; k < D; ++k) yo[k * inner] = std::exp(xo[k * inner] - mx) / z;
      }
    }
  });
  // Saves nothing extra: both rules need only the output y (the node's own data).
  //   softmax:      dx = y ⊙ (g − Σ_k g_k y_k)
  //   log_softmax:  dx = g − softmax(x) · Σ_k g_k,   softmax(x) = exp(y)
  return record(out, name, {a}, [a, outer, D, inner, log](TensorImpl& o) {
    real* ga = grad_of(a);
    if (!ga) return;
    const real* go = o.grad.data();
    const real* y = o.data.data();
    detail::parallel_for(outer > 1 && outer * D * inner > kParallelMin, outer, [&](index_t oo) {
      for (index_t i = 0; i < inner; ++i) {
        const index_t base = oo * D * inner + i;
        real dot = 0;
        for (index_t k = 0; k < D; ++k) dot += go[base + k * inner] * (log ? real(1) : y[base + k * inner]);
        for (index_t k = 0; k < D; ++k) {
          const index_t j = base + k * inner;
          ga[j] += log ? go[j] - std::exp(y[j]) * dot : y[j] * (go[j] - dot);
        }
      }
    });
  });
}

}  // namespace

Tensor sum(const Tensor& a) { return reduce_all("sum", a, false); }
Tensor mean(const Tensor& a) { return reduce_all("mean", a, true); }
Tensor sum(const Tensor& a, int dim, bool keepdim) { return reduce_dim("sum", a, dim, keepdim, false); }
Tensor mean(const Tensor& a, int dim, bool keepdim) { return reduce_dim("mean", a, dim, keepdim, true); }
Tensor softmax(const Tensor& a, int dim) { return softmax_impl("softmax", a, dim, false); }
Tensor log_softmax(const Tensor& a, int dim) { return softmax_impl("log_softmax", a, dim, true); }

}  // namespace choreo
