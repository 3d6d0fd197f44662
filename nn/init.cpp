// See init.h.
#include "nn/init.h"

#include <cmath>
#include <stdexcept>

namespace choreo::nn::init {

index_t fan_in(const Shape& w) {
  if (w.ndim < 2) throw std::invalid_argument("fan_in: weight " + w.str() + " needs at least 2 dims");
  index_t receptive = 1;
  for (int i = 2; i < w.ndim; ++i) receptive *= w[i];
  return w[1] * receptive;
}

void uniform(Tensor& t, double bound, Generator& gen) {
  fill_uniform(t, static_cast<real>(-bound), static_cast<real>(bound), gen);
}

void kaiming_uniform_a_sqrt5(Tensor& weight, Generator& gen) {
  // gain = √(2/(1+a²)) = √(1/3); bound = √3 · gain / √fan_in = 1/√fan_in
  const index_t f = fan_in(weight.shape());
  uniform(weight, f > 0 ? 1.0 / std::sqrt(static_cast<double>(f)) : 0.0, gen);
}

void kaiming_uniform_relu(Tensor& weight, Generator& gen) {
  // gain = √2; bound = √3 · gain / √fan_in = √(6 / fan_in)
  const index_t f = fan_in(weight.shape());
  uniform(weight, f > 0 ? std::sqrt(6.0 / static_cast<double>(f)) : 0.0, gen);
}

void normal(Tensor& t, double mean, double stddev, Generator& gen) {
  fill_normal(t, static_cast<real>(mean), static_cast<real>(stddev), gen);
}

}  // namespace choreo::nn::init
