// The fused LSTM layer as an autograd op: shape checks, then lstm_forward / lstm_backward
// (kernels_lstm.cpp).
#include <stdexcept>
#include <string>

#include "core/autograd.h"
#include "core/kernels.h"
#include "core/ops.h"

namespace choreo {

Tensor lstm(const Tensor& x, const Tensor& h0, const Tensor& c0, const Tensor& w_ih, const Tensor& w_hh,
            const Tensor& b_ih, const Tensor& b_hh, const Tensor& peephole, bool reverse, Tensor* c_n) {
  if (x.dim() != 3 || w_ih.dim() != 2 || w_ih.size(1) != x.size(2) || w_ih.size(0) % 4 != 0)
    throw std::invalid_argument("lstm: input " + x.shape().str() + " vs w_ih " + w_ih.shape().str() +
                                " (need [N, T, I] and [4Hd, I])");
  const index_t N = x.size(0), T = x.size(1), I = x.size(2), Hd = w_ih.size(0) / 4;
  check_same_shape("lstm: w_hh", w_hh.shape(), Shape{4 * Hd, Hd});
  if (b_ih.defined()) check_same_shape("lstm: b_ih", b_ih.shape(), Shape{4 * Hd});
  if (b_hh.defined()) check_same_shape("lstm: b_hh", b_hh.shape(), Shape{4 * Hd});
  if (peephole.defined()) check_same_shape("lstm: peephole", peephole.shape(), Shape{3 * Hd});
  if (h0.defined()) check_same_shape("lstm: h0", h0.shape(), Shape{N, Hd});
  if (c0.defined()) check_same_shape("lstm: c0", c0.shape(), Shape{N, Hd});
  auto ptr = [](const Tensor& t) -> const real* { return t.defined() ? t.data() : nullptr; };
  NodeInputs inputs{x, w_ih, w_hh};
  for (const Tensor* t : {&h0, &c0, &b_ih, &b_hh, &peephole})
    if (t->defined()) inputs.push_back(*t);
  const bool rec = needs_grad(inputs);
  Tensor out = Tensor::empty({N, T, Hd});
  // Saves (besides the inputs and the output itself) the gates i, f, g, o and the cell state c of
  // every step: cache [N, T, 5Hd]. Nothing is cached when no gradient is needed (inference).
  // Rule: backward through time over the steps in reverse reading order, carrying dh and dc, with
  // d = dh + G_t, c = c_prev and c' = this step's cell. From h' = o ⊙ tanh(c') and c' = f ⊙ c + i ⊙ g:
  //   dâ_o = d ⊙ tanh(c') ⊙ o(1 − o),
  //   dc'  = dc + d ⊙ o ⊙ (1 − tanh²(c')) + dâ_o ⊙ p_o,
  //   dâ_i = dc' ⊙ g ⊙ i(1 − i),  dâ_f = dc' ⊙ c ⊙ f(1 − f),  dâ_g = dc' ⊙ i ⊙ (1 − g²);
  //   dc_prev = dc' ⊙ f + dâ_i ⊙ p_i + dâ_f ⊙ p_f,   dh_prev = dâ·W_hh   (dâ = [dâ_i, dâ_f, dâ_g, dâ_o]).
  // Then over all N·T rows at once: dx = dâ·W_ih, dW_ih += dâᵀ·x, dW_hh += dâᵀ·h_prev,
  // db_ih = db_hh += Σ dâ, dp_i += Σ dâ_i ⊙ c, dp_f += Σ dâ_f ⊙ c, dp_o += Σ dâ_o ⊙ c'.
  Tensor cache = rec ? Tensor::empty({N, T, 5 * Hd}) : Tensor();
  if (c_n) *c_n = Tensor::empty({N, Hd});
  kernels::lstm_forward(out.data(), rec ? cache.data() : nullptr, x.data(), ptr(h0), ptr(c0), w_ih.data(),
                        w_hh.data(), ptr(b_ih), ptr(b_hh), ptr(peephole), N, T, I, Hd, reverse,
                        c_n ? c_n->data() : nullptr);
  return record(out, "lstm", std::move(inputs), [=](TensorImpl& o) {
    kernels::lstm_backward(grad_of(x), grad_of(h0), grad_of(c0), grad_of(w_ih), grad_of(w_hh), grad_of(b_ih),
                           grad_of(b_hh), grad_of(peephole), o.grad.data(), o.data.data(), cache.data(), x.data(),
                           ptr(h0), ptr(c0), w_ih.data(), w_hh.data(), ptr(peephole), N, T, I, Hd, reverse);
  });
}

}  // namespace choreo
