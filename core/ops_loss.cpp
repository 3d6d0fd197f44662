// Losses: NLL (with ignore_index masking), cross-entropy, L1, MSE and the geodesic rotation distance.
// Each returns a scalar tensor; each backward rule adds into the inputs' gradients.
#include <cmath>
#include <stdexcept>
#include <string>

#include "core/alloc.h"
#include "core/autograd.h"
#include "core/kernels.h"
#include "core/ops.h"
#include "core/ops_util.h"

namespace choreo {

Tensor nll_loss(const Tensor& logp, IdSpan targets, int ignore_index) {
  if (logp.dim() != 2 || logp.size(0) != static_cast<index_t>(targets.size()))
    throw std::invalid_argument("nll_loss: log-probabilities " + logp.shape().str() + " vs targets [" +
                                std::to_string(targets.size()) + "] (need [M, C] and M targets)");
  const index_t M = logp.size(0), C = logp.size(1);
  index_t count = 0;
  double s = 0;
  for (index_t m = 0; m < M; ++m) {
    const int t = targets[static_cast<size_t>(m)];
    if (t == ignore_index) continue;
    if (t < 0 || t >= C)
      throw std::invalid_argument("nll_loss: target " + std::to_string(t) + " out of range for " +
                                  logp.shape().str());
    s -= logp.data()[m * C + t];
    ++count;
  }
  // All rows masked: the loss is 0 and so is every gradient (PyTorch would give NaN).
  Tensor out = Tensor::scalar(count ? static_cast<real>(s / static_cast<double>(count)) : real(0));
  // Saves a copy of the targets and the unmasked count.
  // Rule: L = −(1/count) Σ_{unmasked m} logp[m, t_m]  →  dlogp[m, t_m] −= G/count on unmasked rows.
  return record(out, "nll_loss", {logp},
                [logp, targets = CachedArray<int>(targets.data(), targets.size()), ignore_index, count, C](TensorImpl& o) {
    real* g = grad_of(logp);
    if (!g || count == 0) return;
    const real go = o.grad.data()[0] / static_cast<real>(count);
    for (size_t m = 0; m < targets.size(); ++m)
      if (targets[m] != ignore_index) g[static_cast<index_t>(m) * C + targets[m]] -= go;
  });
}

Tensor cross_entropy(const Tensor& logits, IdSpan targets, int ignore_index) {
  if (logits.dim() != 2)
    throw std::invalid_argument("cross_entropy: logits " + logits.shape().str() + " must be [M, C]");
  return nll_loss(log_softmax(logits, 1), targets, ignore_index);
}

namespace {
// Mean over elements of f(pred − target); df is the derivative of f at d = pred − target.
template <class F, class DF>
Tensor pointwise_loss(const char* name, const Tensor& pred, const Tensor& target, F f, DF df) {
  check_same_shape(name, pred.shape(), target.shape());
  const index_t n = pred.numel();
  double s = 0;
  for (index_t i = 0; i < n; ++i) s += f(pred.data()[i] - target.data()[i]);
  Tensor out = Tensor::scalar(static_cast<real>(n ? s / static_cast<double>(n) : 0.0));
  // Saves both inputs (the rule needs pred − target).
  // Rule: L = (1/n) Σ f(p_i − t_i)  →  dp_i += G·f'(p_i − t_i)/n,  dt_i −= the same.
  // (l1: f' = sign(d), 0 at 0;  mse: f' = 2d.)
  return record(out, name, {pred, target}, [pred, target, df](TensorImpl& o) {
    real* gp = grad_of(pred);
    real* gt = grad_of(target);
    const index_t n = pred.numel();
    const real go = o.grad.data()[0] / static_cast<real>(n ? n : 1);
    const real* p = pred.data();
    const real* t = target.data();
    detail::parallel_for(n > detail::kParallelMin, n, [&](index_t i) {
      const real g = go * df(p[i] - t[i]);
      if (gp) gp[i] += g;
      if (gt) gt[i] -= g;
    });
  });
}
}  // namespace

Tensor l1_loss(const Tensor& pred, const Tensor& target) {
  // d|d|/dd = sign(d), 0 at exactly 0 (PyTorch's convention).
  return pointwise_loss("l1_loss", pred, target, [](real d) { return double(std::abs(d)); },
                        [](real d) { return d > 0 ? real(1) : (d < 0 ? real(-1) : real(0)); });
}

Tensor mse_loss(const Tensor& pred, const Tensor& target) {
  return pointwise_loss("mse_loss", pred, target, [](real d) { return double(d) * d; },
                        [](real d) { return 2 * d; });
}

Tensor geodesic_loss(const Tensor& pred, const Tensor& target, Reduction r) {
  check_same_shape("geodesic_loss", pred.shape(), target.shape());
  if (pred.dim() < 1 || pred.size(-1) != 4)
    throw std::invalid_argument("geodesic_loss: quaternions need a last dim of 4, got " + pred.shape().str());
  const index_t Q = pred.numel() / 4;
  const double total = kernels::geodesic_forward(nullptr, pred.data(), target.data(), Q);
  const real scale = (r == Reduction::Mean) ? real(1) / static_cast<real>(Q ? Q : 1) : real(1);
  Tensor out = Tensor::scalar(static_cast<real>(total * scale));
  // Saves the two inputs; backward recomputes the per-quaternion rotation (cheaper than storing it).
  // Rule, per quaternion, scaled by G (and by 1/Q for the mean): with q̂ = p/|p|, (w, v) = conj(q̂) ⊗ t
  // and θ = 2·atan2(|v|, |w|),
  //   dθ/dw = −2|v|·sign(w) / (w² + |v|²),   dθ/dv = 2|w|·v / (|v|·(w² + |v|²))
  //   (dθ/dv taken as 0 for |v| ≤ kGeodesicTinyVec = max(1e-12, 16 ε): zero angle, a finite subgradient);
  //   then through the bilinear product: ∂(w, v)/∂t = conj(q̂) ⊗ e_j, ∂(w, v)/∂conj(q̂) = e_j ⊗ t,
  //   and the normalisation: dp = (I − q̂ q̂ᵀ)·dq̂ / |p|.
  return record(out, "geodesic_loss", {pred, target}, [pred, target, scale, Q](TensorImpl& o) {
    kernels::geodesic_backward(grad_of(pred), grad_of(target), o.grad.data()[0] * scale, pred.data(), target.data(),
                               Q);
  });
}

}  // namespace choreo
