// LSTM module over core's fused lstm op: batch-first, PyTorch gate order (i, f, g, o) and parameter
// names (weight_ih_l0 [4H, I], weight_hh_l0 [4H, H], bias_ih_l0 [4H], bias_hh_l0 [4H], then _l1 …; the
// reverse direction of a bidirectional layer adds the suffix _reverse), every parameter initialised
// U(−1/√H, 1/√H) like torch.nn.LSTM. Optional peephole connections (Graves; PyTorch has none):
// peephole_l0 [3H] = (p_i, p_f, p_o), see core/ops.h.
//
// Shapes: x [N, T, I]; h0, c0 / h_n, c_n [num_layers · D, N, H] with D = 2 if bidirectional
// (undefined h0, c0 = zeros); output [N, T, D·H] (forward direction first, as in PyTorch).
// c_n carries values only, no gradient (core/ops.h, lstm).
#pragma once

#include "nn/layers.h"

namespace choreo::nn {

struct LSTMOptions {
  LSTMOptions(index_t input, index_t hidden) : input_size_(input), hidden_size_(hidden) {}
  CHOREO_ARG(index_t, input_size);
  CHOREO_ARG(index_t, hidden_size);
  CHOREO_ARG(int, num_layers) = 1;
  CHOREO_ARG(bool, bias) = true;
  CHOREO_ARG(bool, batch_first) = true;  // the only layout supported; false is rejected
  CHOREO_ARG(bool, bidirectional) = false;
  CHOREO_ARG(bool, peephole) = false;
};

struct LSTMOutput {
  Tensor output;  // [N, T, D·H]
  Tensor h_n;     // [num_layers · D, N, H]
  Tensor c_n;     // [num_layers · D, N, H], no gradient
};

class LSTM : public Module {
 public:
  LSTM(LSTMOptions o, Generator& gen);
  LSTMOutput forward(const Tensor& x, const Tensor& h0, const Tensor& c0);
  Tensor forward(const Tensor& x) override { return forward(x, Tensor(), Tensor()).output; }
  std::string describe() const override;
  void reset_parameters(Generator& gen);
  int directions() const { return options.bidirectional() ? 2 : 1; }
  LSTMOptions options;
  // One direction of one layer; layers[l * directions() + d].
  struct Direction { Tensor w_ih, w_hh, b_ih, b_hh, peephole; };
  std::vector<Direction> layers;
};

}  // namespace choreo::nn
