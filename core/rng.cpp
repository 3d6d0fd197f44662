// Philox4x32-10 and the fills built on it. See rng.h.
#include "core/rng.h"

#include "core/ops_util.h"

#include <cmath>
#include <numeric>
#include <vector>

namespace choreo {

std::array<std::uint32_t, 4> philox4x32(std::array<std::uint32_t, 4> c, std::array<std::uint32_t, 2> k) {
  constexpr std::uint32_t M0 = 0xD2511F53u, M1 = 0xCD9E8D57u, W0 = 0x9E3779B9u, W1 = 0xBB67AE85u;
  for (int round = 0; round < 10; ++round) {
    const std::uint64_t p0 = static_cast<std::uint64_t>(M0) * c[0];
    const std::uint64_t p1 = static_cast<std::uint64_t>(M1) * c[2];
    const std::uint32_t hi0 = static_cast<std::uint32_t>(p0 >> 32), lo0 = static_cast<std::uint32_t>(p0);
    const std::uint32_t hi1 = static_cast<std::uint32_t>(p1 >> 32), lo1 = static_cast<std::uint32_t>(p1);
    c = {hi1 ^ c[1] ^ k[0], lo1, hi0 ^ c[3] ^ k[1], lo0};
    k[0] += W0;
    k[1] += W1;
  }
  return c;
}

std::array<std::uint32_t, 4> Generator::block(std::uint64_t counter) const {
  return philox4x32({static_cast<std::uint32_t>(counter), static_cast<std::uint32_t>(counter >> 32), 0u, 0u},
                    {static_cast<std::uint32_t>(seed_), static_cast<std::uint32_t>(seed_ >> 32)});
}

double Generator::uniform() {
  auto b = block(reserve(1));
  return u01_from_bits(b[0], b[1]);
}

double Generator::normal() {
  auto b = block(reserve(1));
  const double u1 = 1.0 - u01_from_bits(b[0], b[1]);  // (0, 1]
  const double u2 = u01_from_bits(b[2], b[3]);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

std::uint32_t Generator::randint(std::uint32_t n) {
  return static_cast<std::uint32_t>(uniform() * n) % (n ? n : 1);
}

// Each element i takes 2 words of block (base + i/2), so value i is the same however the loop is split.
void fill_uniform(Tensor& t, real lo, real hi, Generator& gen) {
  const index_t n = t.numel();
  const std::uint64_t base = gen.reserve(static_cast<std::uint64_t>((n + 1) / 2));
  real* p = t.data();
  detail::parallel_for(n > 65536, (n + 1) / 2, [&](index_t j) {
    auto b = gen.block(base + static_cast<std::uint64_t>(j));
    for (int h = 0; h < 2 && 2 * j + h < n; ++h) {
      const double u = u01_from_bits(b[static_cast<size_t>(2 * h)], b[static_cast<size_t>(2 * h + 1)]);
      p[2 * j + h] = static_cast<real>(lo + (hi - lo) * u);
    }
  });
}

// Box–Muller on block (base + i): one normal per block keeps value i independent of the split.
void fill_normal(Tensor& t, real mean, real stddev, Generator& gen) {
  const index_t n = t.numel();
  const std::uint64_t base = gen.reserve(static_cast<std::uint64_t>(n));
  real* p = t.data();
  detail::parallel_for(n > 65536, n, [&](index_t i) {
    auto b = gen.block(base + static_cast<std::uint64_t>(i));
    const double u1 = 1.0 - u01_from_bits(b[0], b[1]);
    const double u2 = u01_from_bits(b[2], b[3]);
    p[i] = static_cast<real>(mean + stddev * std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2));
  });
}

std::vector<int> randperm(int n, Generator& gen) {
  std::vector<int> v(static_cast<size_t>(n));
  std::iota(v.begin(), v.end(), 0);
  for (int i = n - 1; i > 0; --i) std::swap(v[static_cast<size_t>(i)], v[gen.randint(static_cast<std::uint32_t>(i + 1))]);
  return v;
}

}  // namespace choreo
