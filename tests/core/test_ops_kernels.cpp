// Kernel checks that are not rows of the op-case table (benchmarks/op_cases.h, run by
// test_op_cases.cpp), float build: gemm is a building block with no op of its own (every transpose and
// accumulate flag, and bit-equality with Eigen's own product), and the geodesic angle is held against
// the exact angle rather than against a reference kernel.
#include <catch2/catch.hpp>
#include <cstring>

#include "benchmarks/op_cases.h"
#include "core/kernels.h"
#include "tests/core/test_ops_util.h"

using namespace choreo;
using namespace choreo::test;
namespace k = choreo::kernels;

namespace {
Generator& gen() {
  static Generator g(7);
  return g;
}
using Vec = std::vector<real>;
Vec zeros(index_t n) { return Vec(static_cast<size_t>(n), real(0)); }
// Gradient buffers start from random values: backward must ADD into them, not overwrite.
Vec prefilled(index_t n) { return randn_vec(n, gen(), 0.1f); }
}  // namespace

TEST_CASE("kernels: gemm matches the reference for every transpose and across tiles", "[kernels]") {
  const index_t M = 300, Nc = 2100, K = 37;  // more than one tile in both directions
  Vec A = randn_vec(M * K, gen()), B = randn_vec(K * Nc, gen());
  for (bool ta : {false, true})
    for (bool tb : {false, true})
      for (bool acc : {false, true}) {
        Vec c0 = prefilled(M * Nc), c1 = c0;
        k::gemm(ta, tb, M, Nc, K, A.data(), B.data(), c0.data(), acc);
        k::gemm_ref(ta, tb, M, Nc, K, A.data(), B.data(), c1.data(), acc);
        INFO("ta " << ta << " tb " << tb << " accumulate " << acc);
        CHECK(opcases::compare_values("C", c0.data(), c1.data(), M * Nc, opcases::Tolerance{}.kernel_forward) == "");
      }
}

TEST_CASE("kernels: gemm (Eigen kernel, scratch packing buffers) equals Eigen's own product bit for bit", "[kernels]") {
  // One output tile (M <= 256, N <= 2048), so the product Eigen runs is the whole matrix: the block
  // sizes, and with them every sum, must be exactly those of Eigen's expression.
  using RowMat = Eigen::Matrix<real, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  struct Shape { index_t M, N, K; };
  for (const Shape sh : {Shape{200, 1500, 480}, Shape{64, 300, 2048}, Shape{3, 4, 5}, Shape{1, 90, 70}, Shape{90, 1, 70}}) {
    for (int t = 0; t < 4; ++t) {
      const bool ta = t & 1, tb = t & 2;
      INFO("M " << sh.M << " N " << sh.N << " K " << sh.K << " ta " << ta << " tb " << tb);
      const Vec a = randn_vec(sh.M * sh.K, gen()), b = randn_vec(sh.K * sh.N, gen()), c0 = randn_vec(sh.M * sh.N, gen());
      Vec c = c0;
      k::gemm(ta, tb, sh.M, sh.N, sh.K, a.data(), b.data(), c.data(), true);
      Eigen::Map<const RowMat> A(a.data(), ta ? sh.K : sh.M, ta ? sh.M : sh.K);
      Eigen::Map<const RowMat> B(b.data(), tb ? sh.N : sh.K, tb ? sh.K : sh.N);
      RowMat e = Eigen::Map<const RowMat>(c0.data(), sh.M, sh.N);
      if (!ta && !tb) e.noalias() += A * B;
      if (!ta && tb) e.noalias() += A * B.transpose();
      if (ta && !tb) e.noalias() += A.transpose() * B;
      if (ta && tb) e.noalias() += A.transpose() * B.transpose();
      CHECK(std::memcmp(c.data(), e.data(), sizeof(real) * c.size()) == 0);
    }
  }
}

TEST_CASE("kernels: geodesic angle is accurate to float rounding over the whole range [0, pi]", "[kernels]") {
  // pred = a scaled identity, target = a rotation by a known angle about a varying axis. The fast
  // kernel's own atan2 (range reduction at tan(pi/8) and at s = c) must hold every angle to a few
  // float ulps, on both sides of each reduction and at the ends.
  const index_t Q = 20001;
  Vec p(static_cast<size_t>(4 * Q)), t(static_cast<size_t>(4 * Q)), a = zeros(Q);
  std::vector<double> want(static_cast<size_t>(Q));
  const double pi = 3.14159265358979323846;
  for (index_t q = 0; q < Q; ++q) {
    const double th = pi * double(q) / double(Q - 1);
    const double ax[3] = {std::cos(0.7 * q), std::sin(0.7 * q) * std::cos(1.3 * q), std::sin(0.7 * q) * std::sin(1.3 * q)};
    p[4 * q] = real(1.7);
    p[4 * q + 1] = p[4 * q + 2] = p[4 * q + 3] = 0;
    t[4 * q] = static_cast<real>(std::cos(th / 2));
    for (int j = 0; j < 3; ++j) t[4 * q + 1 + j] = static_cast<real>(std::sin(th / 2) * ax[j]);
    want[static_cast<size_t>(q)] = th;
  }
  k::geodesic_forward(a.data(), p.data(), t.data(), Q);
  double worst = 0;
  for (index_t q = 0; q < Q; ++q) worst = std::max(worst, std::abs(double(a[q]) - want[static_cast<size_t>(q)]));
  CHECK(worst < 1e-6);  // the float target itself is only good to ~2e-7 rad
}
