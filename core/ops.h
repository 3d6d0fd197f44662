// The differentiable ops. Each op computes its forward, and — when recording — attaches a node whose
// rule adds into its inputs' gradients. Implementations live next to their backward rules in the
// ops_*.cpp files named below (heavy kernels in core/kernels.h); the finite-difference, fused,
// fast-vs-reference and determinism checks all run from one table of op cases, benchmarks/op_cases.cpp.
//
// Dims glossary used across the ops: N batch, C channels (Ci in, Co out), H/W image height/width,
// L sequence length (conv1d), T time steps (GRU), I input features, Hd hidden size, K kernel size.
#pragma once
#include <cstddef>
#include <initializer_list>
#include <vector>

#include "core/rng.h"
#include "core/tensor.h"

namespace choreo {

// A read-only view of integer ids (class targets, token ids) for the ops and models that take them:
// a std::vector<int> or a braced list ({y}) converts to it without building a vector. Valid for the
// call only; an op that needs the ids in backward copies them.
class IdSpan {
 public:
  IdSpan(const std::vector<int>& v) : p_(v.data()), n_(v.size()) {}
  // A braced list's array lives until the end of the caller's full expression, i.e. through the
  // whole call the IdSpan is passed to (never store an IdSpan made from one).
  IdSpan(std::initializer_list<int> l) : n_(l.size()) { p_ = l.begin(); }
  IdSpan(const int* p, std::size_t n) : p_(p), n_(n) {}
  const int* data() const { return p_; }
  std::size_t size() const { return n_; }
  bool empty() const { return n_ == 0; }
  const int* begin() const { return p_; }
  const int* end() const { return p_ + n_; }
  int operator[](std::size_t i) const { return p_[i]; }

 private:
  const int* p_;
  std::size_t n_;
};

// ---- elementwise (ops_elementwise.cpp) ----------------------------------------------------------
// Binary ops broadcast NumPy-style (trailing dims aligned, size-1 dims stretch); backward sums the
// gradient over the broadcast dims.
Tensor add(const Tensor& a, const Tensor& b);
Tensor sub(const Tensor& a, const Tensor& b);
Tensor mul(const Tensor& a, const Tensor& b);
Tensor div(const Tensor& a, const Tensor& b);
Tensor add_scalar(const Tensor& a, real s);
Tensor mul_scalar(const Tensor& a, real s);
Tensor neg(const Tensor& a);
Tensor relu(const Tensor& a);
Tensor sigmoid(const Tensor& a);
Tensor tanh(const Tensor& a);
Tensor exp(const Tensor& a);
Tensor log(const Tensor& a);
Tensor sqrt(const Tensor& a);
Tensor square(const Tensor& a);
Tensor abs(const Tensor& a);

// ---- linear algebra (ops_linalg.cpp) ------------------------------------------------------------
Tensor matmul(const Tensor& a, const Tensor& b);  // [M,K] x [K,N] -> [M,N]; or batched [B,M,K] x [B,K,N]
// x [..., I], weight [O, I] (PyTorch layout), bias [O] or undefined -> [..., O]
Tensor linear(const Tensor& x, const Tensor& weight, const Tensor& bias);

// ---- reductions and normalisations (ops_reduce.cpp) ---------------------------------------------
Tensor sum(const Tensor& a);                                  // all elements -> scalar
Tensor sum(const Tensor& a, int dim, bool keepdim = false);
Tensor mean(const Tensor& a);
Tensor mean(const Tensor& a, int dim, bool keepdim = false);
Tensor softmax(const Tensor& a, int dim = -1);
Tensor log_softmax(const Tensor& a, int dim = -1);

// ---- shape ops (ops_shape.cpp) ------------------------------------------------------------------
Tensor reshape(const Tensor& a, const Shape& s);    // one dim may be -1? no: give the full shape
Tensor transpose(const Tensor& a, int d0, int d1);  // materialised (contiguous) copy
Tensor concat(const std::vector<Tensor>& xs, int dim);
Tensor concat(std::initializer_list<Tensor> xs, int dim);  // concat({a, b}, 1) without a vector
Tensor slice(const Tensor& a, int dim, index_t start, index_t end);  // [start, end)
Tensor pad(const Tensor& a, int dim, index_t before, index_t after, real value = 0);
// rows of weight [V, D] picked by indices (values in [0, V)), index shape idx_shape -> idx_shape + [D]
Tensor embedding(const Tensor& weight, IdSpan indices, const Shape& idx_shape);

// ---- regularisation (ops_elementwise.cpp) -------------------------------------------------------
// Inverted dropout: zero with probability p, scale survivors by 1/(1-p). Identity when !training.
// Mask element i depends only on (generator state, i): bit-identical at any thread count.
Tensor dropout(const Tensor& a, real p, Generator& gen, bool training);

// ---- convolutions and pooling (ops_conv.cpp) ----------------------------------------------------
// relu = true fuses a ReLU after the conv: the op is relu(conv(x) + bias) with no separate pass over
// the activations (and its rule masks the gradient on the fly) — what nn::Sequential uses for its
// Conv → ReLU pairs.
struct Conv1dArgs {
  int stride = 1, padding = 0, dilation = 1;
  bool relu = false;
};
// x [N, Ci, L], weight [Co, Ci, K], bias [Co] or undefined -> [N, Co, Lout]
Tensor conv1d(const Tensor& x, const Tensor& weight, const Tensor& bias, Conv1dArgs args = {});
struct Conv2dArgs {
  int stride = 1, padding = 0;
  bool relu = false;  // conv2d only (conv_transpose2d rejects it)
};
// x [N, Ci, H, W], weight [Co, Ci, KH, KW], bias [Co] or undefined -> [N, Co, Hout, Wout]
Tensor conv2d(const Tensor& x, const Tensor& weight, const Tensor& bias, Conv2dArgs args = {});
// x [N, Ci, H, W], weight [Ci, Co, KH, KW] (PyTorch's transposed layout), bias [Co]
Tensor conv_transpose2d(const Tensor& x, const Tensor& weight, const Tensor& bias, Conv2dArgs args = {});
// x [N, C, H, W] -> [N, C, H/k, W/k] (floor), window k, stride = k unless given
Tensor max_pool2d(const Tensor& x, int kernel, int stride = 0);

// ---- recurrent (ops_gru.cpp, ops_lstm.cpp) ------------------------------------------------------
// One GRU layer over a sequence, batch-first, PyTorch semantics and gate order (r, z, n):
//   r = σ(W_ir x + b_ir + W_hr h + b_hr), z = σ(W_iz x + b_iz + W_hz h + b_hz)
//   n = tanh(W_in x + b_in + r ⊙ (W_hn h + b_hn)),  h' = (1 − z) ⊙ n + z ⊙ h
// x [N, T, I], h0 [N, Hd] or undefined (zeros), w_ih [3Hd, I], w_hh [3Hd, Hd], b_ih/b_hh [3Hd]
// -> outputs [N, T, Hd] (the last step is the final hidden state).
Tensor gru(const Tensor& x, const Tensor& h0, const Tensor& w_ih, const Tensor& w_hh, const Tensor& b_ih,
           const Tensor& b_hh);

// One LSTM layer over a sequence, batch-first, PyTorch semantics and gate order (i, f, g, o), with
// optional peephole connections (Graves; madmom's beat networks use them):
//   i = σ(W_ii x + b_ii + W_hi h + b_hi + p_i ⊙ c), f = σ(W_if x + … + p_f ⊙ c), g = tanh(W_ig x + …)
//   c' = f ⊙ c + i ⊙ g,  o = σ(W_io x + … + p_o ⊙ c'),  h' = o ⊙ tanh(c')
// x [N, T, I], h0, c0 [N, Hd] or undefined (zeros), w_ih [4Hd, I], w_hh [4Hd, Hd], b_ih/b_hh [4Hd]
// or undefined, peephole [3Hd] = (p_i, p_f, p_o) or undefined (none). reverse: the sequence is read
// from t = T−1 down to 0 (the reverse direction of a bidirectional layer); output t is still the state
// after reading x_t. -> outputs [N, T, Hd] (the last step read is the final hidden state).
// c_n, if given, receives the final cell state [N, Hd] as values only: it carries no gradient (to carry
// a sequence on in inference; gradients flow through the outputs).
Tensor lstm(const Tensor& x, const Tensor& h0, const Tensor& c0, const Tensor& w_ih, const Tensor& w_hh,
            const Tensor& b_ih, const Tensor& b_hh, const Tensor& peephole = Tensor(), bool reverse = false,
            Tensor* c_n = nullptr);

// ---- losses (ops_loss.cpp) ----------------------------------------------------------------------
// logp [M, C] log-probabilities, targets[M] class ids; targets equal to ignore_index are masked out.
// Mean over the unmasked rows (0 if none).
Tensor nll_loss(const Tensor& logp, IdSpan targets, int ignore_index = -100);
Tensor cross_entropy(const Tensor& logits, IdSpan targets, int ignore_index = -100);
Tensor l1_loss(const Tensor& pred, const Tensor& target);   // mean |pred - target|
Tensor mse_loss(const Tensor& pred, const Tensor& target);  // mean (pred - target)^2
enum class Reduction { Sum, Mean };
// pred, target [..., 4] quaternions (w, x, y, z); pred is normalised first, target assumed unit.
// Angle of the relative rotation, θ = 2·atan2(|v|, |w|) for (w, v) = conj(q̂_pred) ⊗ q_target:
// finite gradient at θ = 0 and well-conditioned near π (no acos of a trace).
Tensor geodesic_loss(const Tensor& pred, const Tensor& target, Reduction r = Reduction::Sum);

// ---- kinematics -------------------------------------------------------------------------------
// Forward kinematics of a kinematic tree: local_rot [..., J, 4] (w, x, y, z; normalised first),
// root_pos [..., 3], offsets [J, 3] (each joint's offset from its parent, in the parent's frame),
// parents [J] (parents[0] = −1, parents[j] < j) -> global joint
// positions [..., J, 3]: P_0 = root, P_j = P_p + G_p·o_j with G_j = G_p ⊗ q̂_j. Rules in ops_kinematics.cpp.
Tensor forward_kinematics(const Tensor& local_rot, const Tensor& root_pos, const Tensor& offsets,
                          const std::vector<int>& parents);

}  // namespace choreo
