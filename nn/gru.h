// GRU module over core's fused gru op: batch-first, PyTorch gate order (r, z, n) and parameter
// names (weight_ih_l0 [3H, I], weight_hh_l0 [3H, H], bias_ih_l0 [3H], bias_hh_l0 [3H], then _l1 …),
// every parameter initialised U(−1/√H, 1/√H) like torch.nn.GRU.
//
// Shapes: x [N, T, I]; h0 / h_n [num_layers, N, H] (undefined h0 = zeros); output [N, T, H].
#pragma once
#include <utility>

#include "nn/layers.h"

namespace choreo::nn {

struct GRUOptions {
  GRUOptions(index_t input, index_t hidden) : input_size_(input), hidden_size_(hidden) {}
  CHOREO_ARG(index_t, input_size);
  CHOREO_ARG(index_t, hidden_size);
  CHOREO_ARG(int, num_layers) = 1;
  CHOREO_ARG(bool, bias) = true;
  CHOREO_ARG(bool, batch_first) = true;  // the only layout supported; false is rejected
};

class GRU : public Module {
 public:
  GRU(GRUOptions o, Generator& gen);
  // Returns (output [N, T, H] of the last layer, h_n [num_layers, N, H]).
  std::pair<Tensor, Tensor> forward(const Tensor& x, const Tensor& h0);
  Tensor forward(const Tensor& x) override { return forward(x, Tensor()).first; }
  std::string describe() const override;
  void reset_parameters(Generator& gen);
  GRUOptions options;
  struct Layer { Tensor w_ih, w_hh, b_ih, b_hh; };
  std::vector<Layer> layers;
};

}  // namespace choreo::nn
