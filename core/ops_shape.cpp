// Shape ops: reshape, transpose, concat, slice, pad and embedding. Every output is a fresh contiguous
// tensor (no views), so each backward rule is a copy (or scatter-add) of the output gradient back.
// Most ops here view a tensor as [outer, D, inner] around the dim they act on. Output shapes are
// edited in place on a Shape copy (no temporary vectors: these run every training step).
#include <cstring>
#include <stdexcept>

#include "core/alloc.h"
#include "core/autograd.h"
#include "core/ops.h"
#include "core/ops_util.h"

namespace choreo {
namespace {

using detail::dims_product;
using detail::normalize_dim;

// Copies `rows` rows of `len` contiguous reals from src (row pitch sp) to dst (row pitch dp).
void copy_rows(real* dst, index_t dp, const real* src, index_t sp, index_t rows, index_t len) {
  for (index_t r = 0; r < rows; ++r) std::memcpy(dst + r * dp, src + r * sp, static_cast<size_t>(len) * sizeof(real));
}
void add_rows(real* dst, index_t dp, const real* src, index_t sp, index_t rows, index_t len) {
  for (index_t r = 0; r < rows; ++r)
    for (index_t j = 0; j < len; ++j) dst[r * dp + j] += src[r * sp + j];
}

}  // namespace

Tensor reshape(const Tensor& a, const Shape& s) {
  if (s.numel() != a.numel())
    throw std::invalid_argument("reshape: cannot reshape " + a.shape().str() + " to " + s.str());
  Tensor out = Tensor::empty(s);
  if (a.numel()) std::memcpy(out.data(), a.data(), static_cast<size_t>(a.numel()) * sizeof(real));
  // Saves nothing but the input handle: the gradient is the output gradient, reinterpreted.
  return record(out, "reshape", {a}, [a](TensorImpl& o) {
    if (pass_grad_through(o, a)) return;  // the same numbers in the same order: hand the buffer over
    real* ga = grad_of(a);
    if (!ga) return;
    const real* go = o.grad.data();
    for (index_t i = 0, n = o.shape.numel(); i < n; ++i) ga[i] += go[i];
  });
}

Tensor transpose(const Tensor& a, int d0, int d1) {
  const Shape& s = a.shape();
  d0 = normalize_dim("transpose", d0, s);
  d1 = normalize_dim("transpose", d1, s);
  const int nd = s.ndim, pad = 4 - nd;
  // Input dims and strides padded to 4 at the front; the output iterates the permuted dims.
  index_t in_dim[4] = {1, 1, 1, 1}, in_stride[4] = {0, 0, 0, 0};
  index_t st = 1;
  for (int i = nd - 1; i >= 0; --i) {
    in_dim[pad + i] = s[i];
    in_stride[pad + i] = st;
    st *= s[i];
  }
  int perm[4] = {0, 1, 2, 3};
  std::swap(perm[pad + d0], perm[pad + d1]);
  index_t od[4], os[4];
  for (int i = 0; i < 4; ++i) {
    od[i] = in_dim[perm[i]];
    os[i] = in_stride[perm[i]];
  }
  Shape out_shape = s;
  std::swap(out_shape.d[static_cast<size_t>(d0)], out_shape.d[static_cast<size_t>(d1)]);
  Tensor out = Tensor::empty(out_shape);
  // f(out_index, in_index) over the output in row-major order; a permutation, so no two outputs
  // touch the same input element.
  auto walk = [od, os](auto&& f) {
    index_t o = 0;
    for (index_t i0 = 0; i0 < od[0]; ++i0)
      for (index_t i1 = 0; i1 < od[1]; ++i1)
        for (index_t i2 = 0; i2 < od[2]; ++i2)
          for (index_t i3 = 0; i3 < od[3]; ++i3, ++o) f(o, i0 * os[0] + i1 * os[1] + i2 * os[2] + i3 * os[3]);
  };
  const real* x = a.data();
  real* y = out.data();
  walk([&](index_t o, index_t i) { y[o] = x[i]; });
  return record(out, "transpose", {a}, [a, walk](TensorImpl& o) {
    real* ga = grad_of(a);
    if (!ga) return;
    const real* go = o.grad.data();
    walk([&](index_t oi, index_t i) { ga[i] += go[oi]; });
  });
}

namespace {
Tensor concat_impl(const Tensor* xs, size_t n, int dim) {
  if (n == 0) throw std::invalid_argument("concat: no tensors");
  const Shape& s0 = xs[0].shape();
  const int d = normalize_dim("concat", dim, s0);
  index_t total = 0;
  for (const Tensor* px = xs; px != xs + n; ++px) {
    const Tensor& x = *px;
    const Shape& s = x.shape();
    bool ok = s.ndim == s0.ndim;
    for (int i = 0; ok && i < s.ndim; ++i) ok = (i == d) || s[i] == s0[i];
    if (!ok)
      throw std::invalid_argument("concat: shape " + s0.str() + " vs " + s.str() + " differ outside dim " +
                                  std::to_string(d));
    total += s[d];
  }
  Shape od = s0;
  od.d[static_cast<size_t>(d)] = total;
  Tensor out = Tensor::empty(od);
  const index_t outer = dims_product(s0, 0, d), inner = dims_product(s0, d + 1, s0.ndim);
  index_t off = 0;
  for (const Tensor* px = xs; px != xs + n; ++px) {
    const index_t len = px->size(d) * inner;
    copy_rows(out.data() + off, total * inner, px->data(), len, outer, len);
    off += len;
  }
  // Saves nothing but the geometry: the input handles are the node's own edges, which the rule
  // reads back through o.grad_fn (so no copy of the list is captured). Each input's gradient is its
  // block of the output gradient.
  return record(out, "concat", NodeInputs(xs, n), [outer, inner, total, d](TensorImpl& o) {
    index_t off = 0;
    for (const Tensor& x : o.grad_fn->inputs) {
      const index_t len = x.size(d) * inner;
      if (real* gx = grad_of(x)) add_rows(gx, len, o.grad.data() + off, total * inner, outer, len);
      off += len;
    }
  });
}
}  // namespace

Tensor concat(const std::vector<Tensor>& xs, int dim) { return concat_impl(xs.data(), xs.size(), dim); }
Tensor concat(std::initializer_list<Tensor> xs, int dim) { return concat_impl(xs.begin(), xs.size(), dim); }

Tensor slice(const Tensor& a, int dim, index_t start, index_t end) {
  const Shape& s = a.shape();
  const int d = normalize_dim("slice", dim, s);
  if (start < 0 || end < start || end > s[d])
    throw std::invalid_argument("slice: range [" + std::to_string(start) + ", " + std::to_string(end) +
                                ") out of bounds for dim " + std::to_string(d) + " of shape " + s.str());
  Shape od = s;
  od.d[static_cast<size_t>(d)] = end - start;
  Tensor out = Tensor::empty(od);
  const index_t outer = dims_product(s, 0, d), inner = dims_product(s, d + 1, s.ndim);
  const index_t in_pitch = s[d] * inner, len = (end - start) * inner, off = start * inner;
  copy_rows(out.data(), len, a.data() + off, in_pitch, outer, len);
  return record(out, "slice", {a}, [a, outer, in_pitch, len, off](TensorImpl& o) {
    if (real* ga = grad_of(a)) add_rows(ga + off, in_pitch, o.grad.data(), len, outer, len);
  });
}

Tensor pad(const Tensor& a, int dim, index_t before, index_t after, real value) {
  const Shape& s = a.shape();
  const int d = normalize_dim("pad", dim, s);
  if (before < 0 || after < 0)
    throw std::invalid_argument("pad: negative padding (" + std::to_string(before) + ", " + std::to_string(after) +
                                ") for shape " + s.str());
  Shape od = s;
  od.d[static_cast<size_t>(d)] = s[d] + before + after;
  Tensor out = Tensor::full(od, value);
  const index_t outer = dims_product(s, 0, d), inner = dims_product(s, d + 1, s.ndim);
  const index_t out_pitch = od[d] * inner, len = s[d] * inner, off = before * inner;
  copy_rows(out.data() + off, out_pitch, a.data(), len, outer, len);
  return record(out, "pad", {a}, [a, outer, out_pitch, len, off](TensorImpl& o) {
    if (real* ga = grad_of(a)) add_rows(ga, len, o.grad.data() + off, out_pitch, outer, len);
  });
}

Tensor embedding(const Tensor& weight, IdSpan indices, const Shape& idx_shape) {
  if (weight.dim() != 2) throw std::invalid_argument("embedding: weight must be [V, D], got " + weight.shape().str());
  if (static_cast<index_t>(indices.size()) != idx_shape.numel())
    throw std::invalid_argument("embedding: " + std::to_string(indices.size()) + " indices for index shape " +
                                idx_shape.str());
  if (idx_shape.ndim > 3)
    throw std::invalid_argument("embedding: index shape " + idx_shape.str() + " has more than 3 dims");
  const index_t V = weight.size(0), D = weight.size(1);
  for (int i : indices)
    if (i < 0 || i >= V)
      throw std::invalid_argument("embedding: index " + std::to_string(i) + " out of range for weight " +
                                  weight.shape().str());
  Shape od = idx_shape;
  od.d[static_cast<size_t>(od.ndim++)] = D;
  Tensor out = Tensor::empty(od);
  for (size_t r = 0; r < indices.size(); ++r)
    std::memcpy(out.data() + static_cast<index_t>(r) * D, weight.data() + indices[r] * D,
                static_cast<size_t>(D) * sizeof(real));
  // Saves a copy of the indices; rows picked twice receive both gradients, added in index order (serial).
  return record(out, "embedding", {weight},
                [weight, indices = CachedArray<int>(indices.data(), indices.size()), D](TensorImpl& o) {
    real* gw = grad_of(weight);
    if (!gw) return;
    const real* go = o.grad.data();
    for (size_t r = 0; r < indices.size(); ++r)
      for (index_t j = 0; j < D; ++j) gw[indices[r] * D + j] += go[static_cast<index_t>(r) * D + j];
  });
}

}  // namespace choreo
