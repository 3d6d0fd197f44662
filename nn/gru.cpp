// GRU module: per-layer parameters and the stacking of layers over core's fused gru op.
#include "nn/gru.h"

#include <cmath>
#include <stdexcept>

#include "nn/init.h"

namespace choreo::nn {

GRU::GRU(GRUOptions o, Generator& gen) : Module("GRU"), options(o) {
  if (o.input_size() <= 0 || o.hidden_size() <= 0 || o.num_layers() <= 0)
    throw std::invalid_argument("GRU: input_size, hidden_size and num_layers must be positive");
  if (!o.batch_first()) throw std::invalid_argument("GRU: only batch_first=true is supported");
  const index_t H = o.hidden_size();
  for (int l = 0; l < o.num_layers(); ++l) {
    const std::string s = "_l" + std::to_string(l);
    const index_t in = l == 0 ? o.input_size() : H;
    Layer L;
    L.w_ih = register_parameter("weight_ih" + s, Tensor::empty({3 * H, in}));
    L.w_hh = register_parameter("weight_hh" + s, Tensor::empty({3 * H, H}));
    if (o.bias()) {
      L.b_ih = register_parameter("bias_ih" + s, Tensor::empty({3 * H}));
      L.b_hh = register_parameter("bias_hh" + s, Tensor::empty({3 * H}));
    }
    layers.push_back(L);
  }
  reset_parameters(gen);
}

void GRU::reset_parameters(Generator& gen) {
  // torch.nn.RNNBase.reset_parameters: every parameter, in registration order, U(−1/√H, 1/√H).
  const double bound = 1.0 / std::sqrt(static_cast<double>(options.hidden_size()));
  for (auto& [name, p] : own_parameters()) {
    Tensor t = p;
    init::uniform(t, bound, gen);
  }
}

std::pair<Tensor, Tensor> GRU::forward(const Tensor& x, const Tensor& h0) {
  const index_t H = options.hidden_size();
  const int nl = options.num_layers();
  if (x.dim() != 3 || x.size(2) != options.input_size())
    throw std::invalid_argument("GRU: input must be [N, T, " + std::to_string(options.input_size()) + "], got " +
                                x.shape().str());
  const index_t N = x.size(0), T = x.size(1);
  if (h0.defined() && h0.shape() != Shape({nl, N, H}))
    throw std::invalid_argument("GRU: h0 must be " + Shape({nl, N, H}).str() + ", got " + h0.shape().str());
  if (T == 0) throw std::invalid_argument("GRU: empty sequence " + x.shape().str());
  Tensor h = x, hn;
  std::vector<Tensor> finals;  // per-layer final states; only a stacked GRU needs the list
  for (int l = 0; l < nl; ++l) {
    Tensor hl0;
    if (h0.defined()) hl0 = nl == 1 ? reshape(h0, {N, H}) : reshape(slice(h0, 0, l, l + 1), {N, H});
    const Layer& L = layers[static_cast<size_t>(l)];
    h = gru(h, hl0, L.w_ih, L.w_hh, L.b_ih, L.b_hh);
    hn = reshape(slice(h, 1, T - 1, T), {1, N, H});
    if (nl > 1) finals.push_back(hn);
  }
  if (nl > 1) hn = concat(finals, 0);
  return {h, hn};
}

std::string GRU::describe() const {
  std::string s = "GRU(" + std::to_string(options.input_size()) + ", " + std::to_string(options.hidden_size());
  if (options.num_layers() != 1) s += ", num_layers=" + std::to_string(options.num_layers());
  return s + ", batch_first)";
}

}  // namespace choreo::nn
