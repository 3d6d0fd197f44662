// LSTM module: per-layer, per-direction parameters and the stacking of layers over core's fused lstm op.
#include "nn/lstm.h"

#include <cmath>
#include <stdexcept>

#include "nn/init.h"

namespace choreo::nn {

LSTM::LSTM(LSTMOptions o, Generator& gen) : Module("LSTM"), options(o) {
  if (o.input_size() <= 0 || o.hidden_size() <= 0 || o.num_layers() <= 0)
    throw std::invalid_argument("LSTM: input_size, hidden_size and num_layers must be positive");
  if (!o.batch_first()) throw std::invalid_argument("LSTM: only batch_first=true is supported");
  const index_t H = o.hidden_size();
  for (int l = 0; l < o.num_layers(); ++l)
    for (int d = 0; d < directions(); ++d) {
      const std::string s = "_l" + std::to_string(l) + (d == 1 ? "_reverse" : "");
      const index_t in = l == 0 ? o.input_size() : directions() * H;
      Direction L;
      L.w_ih = register_parameter("weight_ih" + s, Tensor::empty({4 * H, in}));
      L.w_hh = register_parameter("weight_hh" + s, Tensor::empty({4 * H, H}));
      if (o.bias()) {
        L.b_ih = register_parameter("bias_ih" + s, Tensor::empty({4 * H}));
        L.b_hh = register_parameter("bias_hh" + s, Tensor::empty({4 * H}));
      }
      if (o.peephole()) L.peephole = register_parameter("peephole" + s, Tensor::empty({3 * H}));
      layers.push_back(L);
    }
  reset_parameters(gen);
}

void LSTM::reset_parameters(Generator& gen) {
  // torch.nn.RNNBase.reset_parameters: every parameter, in registration order, U(−1/√H, 1/√H).
  const double bound = 1.0 / std::sqrt(static_cast<double>(options.hidden_size()));
  for (auto& [name, p] : own_parameters()) {
    Tensor t = p;
    init::uniform(t, bound, gen);
  }
}

LSTMOutput LSTM::forward(const Tensor& x, const Tensor& h0, const Tensor& c0) {
  const index_t H = options.hidden_size();
  const int D = directions(), nl = options.num_layers(), ns = nl * D;
  if (x.dim() != 3 || x.size(2) != options.input_size())
    throw std::invalid_argument("LSTM: input must be [N, T, " + std::to_string(options.input_size()) + "], got " +
                                x.shape().str());
  const index_t N = x.size(0), T = x.size(1);
  for (const Tensor* s : {&h0, &c0})
    if (s->defined() && s->shape() != Shape({ns, N, H}))
      throw std::invalid_argument(std::string("LSTM: ") + (s == &h0 ? "h0" : "c0") + " must be " +
                                  Shape({ns, N, H}).str() + ", got " + s->shape().str());
  if (T == 0) throw std::invalid_argument("LSTM: empty sequence " + x.shape().str());
  auto initial = [&](const Tensor& s, int k) {
    if (!s.defined()) return Tensor();
    return ns == 1 ? reshape(s, {N, H}) : reshape(slice(s, 0, k, k + 1), {N, H});
  };
  Tensor h = x;
  std::vector<Tensor> hs, cs;  // per layer and direction: final states [1, N, H]
  for (int l = 0; l < nl; ++l) {
    std::vector<Tensor> outs;
    for (int d = 0; d < D; ++d) {
      const int k = l * D + d;
      const Direction& L = layers[static_cast<size_t>(k)];
      Tensor c_last;
      Tensor o = lstm(h, initial(h0, k), initial(c0, k), L.w_ih, L.w_hh, L.b_ih, L.b_hh, L.peephole, d == 1, &c_last);
      // The last step read: t = T−1 forward, t = 0 in reverse.
      hs.push_back(reshape(d == 1 ? slice(o, 1, 0, 1) : slice(o, 1, T - 1, T), {1, N, H}));
      cs.push_back(reshape(c_last, {1, N, H}));
      outs.push_back(o);
    }
    h = D == 1 ? outs[0] : concat(outs, 2);
  }
  LSTMOutput r;
  r.output = h;
  r.h_n = ns == 1 ? hs[0] : concat(hs, 0);
  r.c_n = ns == 1 ? cs[0] : concat(cs, 0);
  return r;
}

std::string LSTM::describe() const {
  std::string s = "LSTM(" + std::to_string(options.input_size()) + ", " + std::to_string(options.hidden_size());
  if (options.num_layers() != 1) s += ", num_layers=" + std::to_string(options.num_layers());
  if (options.bidirectional()) s += ", bidirectional";
  if (options.peephole()) s += ", peephole";
  return s + ", batch_first)";
}

}  // namespace choreo::nn
