// The library's own random numbers: Philox4x32-10 (Salmon et al., SC 2011), a counter-based
// generator. Draw number i of a fill depends only on (seed, offset + i), so a fill split across
// threads gives the same values as a serial one. Every random draw in choreo takes a Generator.
#pragma once
#include <array>
#include <cstdint>

#include "core/tensor.h"

namespace choreo {

// One Philox4x32-10 block: 4 random 32-bit words for (counter, key).
std::array<std::uint32_t, 4> philox4x32(std::array<std::uint32_t, 4> counter, std::array<std::uint32_t, 2> key);

class Generator {
 public:
  explicit Generator(std::uint64_t seed = 0) : seed_(seed) {}
  std::uint64_t seed() const { return seed_; }
  std::uint64_t offset() const { return offset_; }  // blocks consumed so far (saved in checkpoints)
  void set_state(std::uint64_t seed, std::uint64_t offset) { seed_ = seed; offset_ = offset; }

  // Reserve `blocks` consecutive counter blocks and return the first; a fill of n values uses
  // ceil(n/4) blocks and computes block b's values independently (thread-safe by construction).
  std::uint64_t reserve(std::uint64_t blocks) { std::uint64_t b = offset_; offset_ += blocks; return b; }
  std::array<std::uint32_t, 4> block(std::uint64_t counter) const;

  // Scalar conveniences (each consumes one block).
  double uniform();                    // [0, 1)
  double normal();                     // N(0, 1)
  std::uint32_t randint(std::uint32_t n);  // uniform in [0, n)

 private:
  std::uint64_t seed_;
  std::uint64_t offset_ = 0;
};

// Uniform float in [0,1) from 24 (float) or 53 (double) random bits.
inline double u01_from_bits(std::uint32_t hi, std::uint32_t lo) {
  return static_cast<double>((static_cast<std::uint64_t>(hi) << 21) ^ (lo & 0x1FFFFFu)) * (1.0 / 9007199254740992.0);
}

void fill_uniform(Tensor& t, real lo, real hi, Generator& gen);
void fill_normal(Tensor& t, real mean, real stddev, Generator& gen);
// A random permutation of 0..n-1 (Fisher–Yates driven by gen), for batch sampling.
std::vector<int> randperm(int n, Generator& gen);

}  // namespace choreo
