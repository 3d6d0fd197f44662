// Small helpers shared by the benchmark case files: seeded random tensors. (Their validate steps
// compare through opcases::compare_values, op_cases.h: the comparison the tests use too.)
#pragma once
#include "core/rng.h"
#include "core/tensor.h"

namespace choreo::bench {

// A tensor of N(0, std) values drawn from `gen`.
inline Tensor randn(const Shape& s, Generator& gen, real stddev = 1) {
  Tensor t = Tensor::empty(s);
  fill_normal(t, 0, stddev, gen);
  return t;
}

}  // namespace choreo::bench
