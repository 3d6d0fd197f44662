// A float dot product the compiler can vectorise without reordering the sum: eight running sums
// (lane l takes the terms j ≡ l mod 8), added in a fixed order at the end. A single accumulator
// cannot be vectorised without -ffast-math; these lanes can, and every run adds the same terms in
// the same order, so results stay bit-identical. Used by the filterbank and the decimation FIR.
#pragma once
#include <cstddef>

namespace choreo::audio {

// sum_j a[j] b[j] for j < n. Below 16 terms the lanes cost more than they save: a plain sum.
inline float fixed_order_dot(const float* a, const float* b, size_t n) {
  if (n < 16) {
    float acc = 0.f;
    for (size_t j = 0; j < n; ++j) acc += a[j] * b[j];
    return acc;
  }
  float lane[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  size_t j = 0;
  for (; j + 8 <= n; j += 8)
    for (size_t l = 0; l < 8; ++l) lane[l] += a[j + l] * b[j + l];
  for (; j < n; ++j) lane[j & 7] += a[j] * b[j];
  return ((lane[0] + lane[1]) + (lane[2] + lane[3])) + ((lane[4] + lane[5]) + (lane[6] + lane[7]));
}

}  // namespace choreo::audio
