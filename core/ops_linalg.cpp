// matmul and linear as autograd ops: shape checks, then the kernels of core/kernels.h
// (kernels_gemm.cpp) for both directions.
#include <stdexcept>

#include "core/autograd.h"
#include "core/kernels.h"
#include "core/ops.h"

namespace choreo {

Tensor matmul(const Tensor& a, const Tensor& b) {
  const Shape &sa = a.shape(), &sb = b.shape();
  const bool plain = sa.ndim == 2 && sb.ndim == 2 && sa[1] == sb[0];
  const bool batched = sa.ndim == 3 && sb.ndim == 3 && sa[0] == sb[0] && sa[2] == sb[1];
  if (!plain && !batched)
    throw std::invalid_argument("matmul: shapes " + sa.str() + " and " + sb.str() +
                                " do not multiply ([M,K]x[K,N] or [B,M,K]x[B,K,N])");
  const index_t B = plain ? 1 : sa[0], M = sa[sa.ndim - 2], K = sa[sa.ndim - 1], Nc = sb[sb.ndim - 1];
  Tensor out = Tensor::empty(plain ? Shape{M, Nc} : Shape{B, M, Nc});
  kernels::matmul_forward(out.data(), a.data(), b.data(), B, M, K, Nc);
  // Saves both inputs (each one's gradient needs the other).
  // Rule, per batch entry, with G = out.grad:  C = A·B  →  dA += G·Bᵀ,  dB += Aᵀ·G.
  return record(out, "matmul", {a, b}, [a, b, B, M, K, Nc](TensorImpl& o) {
    kernels::matmul_backward(grad_of(a), grad_of(b), o.grad.data(), a.data(), b.data(), B, M, K, Nc);
  });
}

Tensor linear(const Tensor& x, const Tensor& weight, const Tensor& bias) {
  const Shape &sx = x.shape(), &sw = weight.shape();
  if (sw.ndim != 2 || sx.ndim < 1 || sx[-1] != sw[1])
    throw std::invalid_argument("linear: input " + sx.str() + " vs weight " + sw.str() +
                                " (need x [..., I] and weight [O, I])");
  const index_t I = sw[1], O = sw[0], M = x.numel() / (I ? I : 1);
  if (bias.defined() && (bias.dim() != 1 || bias.size(0) != O))
    throw std::invalid_argument("linear: bias " + bias.shape().str() + " vs weight " + sw.str());
  Shape od = sx;
  od.d[static_cast<size_t>(od.ndim - 1)] = O;
  Tensor out = Tensor::empty(od);
  kernels::linear_forward(out.data(), x.data(), weight.data(), bias.defined() ? bias.data() : nullptr, M, I, O);
  // Saves x and weight (dweight needs x, dx needs weight); the bias gradient needs nothing.
  // Rule, with x flattened to [M, I] and G = out.grad [M, O]:
  //   y = x·Wᵀ + b  →  dx += G·W,  dW += Gᵀ·x,  db += Σ_rows G.
  NodeInputs inputs{x, weight};
  if (bias.defined()) inputs.push_back(bias);
  return record(out, "linear", std::move(inputs), [x, weight, bias, M, I, O](TensorImpl& o) {
    kernels::linear_backward(grad_of(x), grad_of(weight), grad_of(bias), o.grad.data(), x.data(), weight.data(), M, I,
                             O);
  });
}

}  // namespace choreo
