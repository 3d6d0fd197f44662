// The fused GRU layer as an autograd op: shape checks, then gru_forward / gru_backward
// (kernels_gru.cpp).
#include <stdexcept>
#include <string>

#include "core/autograd.h"
#include "core/kernels.h"
#include "core/ops.h"

namespace choreo {

Tensor gru(const Tensor& x, const Tensor& h0, const Tensor& w_ih, const Tensor& w_hh, const Tensor& b_ih,
           const Tensor& b_hh) {
  if (x.dim() != 3 || w_ih.dim() != 2 || w_ih.size(1) != x.size(2) || w_ih.size(0) % 3 != 0)
    throw std::invalid_argument("gru: input " + x.shape().str() + " vs w_ih " + w_ih.shape().str() +
                                " (need [N, T, I] and [3Hd, I])");
  const index_t N = x.size(0), T = x.size(1), I = x.size(2), Hd = w_ih.size(0) / 3;
  check_same_shape("gru: w_hh", w_hh.shape(), Shape{3 * Hd, Hd});
  if (b_ih.defined()) check_same_shape("gru: b_ih", b_ih.shape(), Shape{3 * Hd});
  if (b_hh.defined()) check_same_shape("gru: b_hh", b_hh.shape(), Shape{3 * Hd});
  if (h0.defined()) check_same_shape("gru: h0", h0.shape(), Shape{N, Hd});
  auto ptr = [](const Tensor& t) -> const real* { return t.defined() ? t.data() : nullptr; };
  NodeInputs inputs{x, w_ih, w_hh};
  for (const Tensor* t : {&h0, &b_ih, &b_hh})
    if (t->defined()) inputs.push_back(*t);
  const bool rec = needs_grad(inputs);
  Tensor out = Tensor::empty({N, T, Hd});
  // Saves (besides the inputs and the output itself) the gates r, z, n and W_hn h + b_hn of every
  // step: cache [N, T, 4Hd]. Nothing is cached when no gradient is needed (inference).
  // Rule: backward through time, t = T−1 … 0, with d = dh_t (carried from step t+1, plus G_t) and
  // h = h_{t−1}. From h' = (1 − z) ⊙ n + z ⊙ h, the gate pre-activations get
  //   dn̂ = d ⊙ (1 − z) ⊙ (1 − n²),   dẑ = d ⊙ (h − n) ⊙ z(1 − z),
  //   dr̂ = dn̂ ⊙ (W_hn h + b_hn) ⊙ r(1 − r);
  //   gi_t = [dr̂, dẑ, dn̂] (input side),   gh_t = [dr̂, dẑ, dn̂ ⊙ r] (hidden side),
  //   dh_{t−1} = d ⊙ z + gh_t·W_hh.
  // Then over all N·T rows at once: dx = gi·W_ih, dW_ih += giᵀ·x, dW_hh += ghᵀ·h_prev,
  // db_ih += Σ gi, db_hh += Σ gh.
  Tensor cache = rec ? Tensor::empty({N, T, 4 * Hd}) : Tensor();
  kernels::gru_forward(out.data(), rec ? cache.data() : nullptr, x.data(), ptr(h0), w_ih.data(), w_hh.data(),
                       ptr(b_ih), ptr(b_hh), N, T, I, Hd);
  return record(out, "gru", std::move(inputs), [=](TensorImpl& o) {
    kernels::gru_backward(grad_of(x), grad_of(h0), grad_of(w_ih), grad_of(w_hh), grad_of(b_ih), grad_of(b_hh),
                          o.grad.data(), o.data.data(), cache.data(), x.data(), ptr(h0), w_ih.data(), w_hh.data(), N, T,
                          I, Hd);
  });
}

}  // namespace choreo
