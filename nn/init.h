// PyTorch's default parameter initialisation, drawn from choreo's own Generator. The distributions
// are PyTorch's exactly; the values are not (torch uses its own RNG) — parity tests therefore load
// golden parameters instead of comparing initial values.
//
//   Linear / Conv*d weight: kaiming_uniform_(a=√5)  ⇒ U(−1/√fan_in, 1/√fan_in)
//   Linear / Conv*d bias:   U(−1/√fan_in, 1/√fan_in)
//   fan_in = weight.size(1) · ∏ kernel dims  (for ConvTranspose2d's [Ci, Co, kh, kw] that is Co·kh·kw)
//   GRU: every weight and bias U(−1/√hidden, 1/√hidden);  Embedding: N(0, 1)
#pragma once
#include "core/rng.h"
#include "core/tensor.h"

namespace choreo::nn::init {

// torch.nn.init._calculate_fan_in_and_fan_out's fan_in: dim 1 times the receptive field.
index_t fan_in(const Shape& weight);
void uniform(Tensor& t, double bound, Generator& gen);  // U(−bound, bound)
void kaiming_uniform_a_sqrt5(Tensor& weight, Generator& gen);
// torch.nn.init.kaiming_uniform_(w, nonlinearity='relu'): U(−√(6/fan_in), √(6/fan_in)). Not a
// default of any module: deep plain ReLU stacks train with it where the default's variance
// (a third of it) fades layer by layer.
void kaiming_uniform_relu(Tensor& weight, Generator& gen);
void normal(Tensor& t, double mean, double stddev, Generator& gen);

}  // namespace choreo::nn::init
