// Every parallel op gives bit-identical values and gradients at 1 and 2 OpenMP threads (float build).
// Sizes are chosen so the parallel paths actually run (batch splits, GEMM tiles, chunked sums).
#include <catch2/catch.hpp>

#include <cstring>

#include "core/autograd.h"
#include "core/ops.h"
#include "tests/core/test_ops_util.h"

using namespace choreo;
using namespace choreo::test;

namespace {

using Outputs = std::vector<std::vector<real>>;

// Builds fresh inputs from a fixed seed, runs f forward and backward with a seeded upstream gradient,
// and returns the output and every input gradient.
Outputs run_op(const std::vector<Shape>& shapes, const std::function<Tensor(const std::vector<Tensor>&)>& f) {
  Generator g(31);
  std::vector<Tensor> xs;
  for (const Shape& s : shapes) xs.push_back(randn_t(s, g, 0.5f, true));
  Tensor y = f(xs);
  Outputs out{y.to_vector()};
  Tensor up = randn_t(y.shape(), g);
  y.backward(up);
  for (Tensor& x : xs) out.push_back(x.grad_tensor().to_vector());
  return out;
}

bool bit_identical(const Outputs& a, const Outputs& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i)
    if (a[i].size() != b[i].size() ||
        std::memcmp(a[i].data(), b[i].data(), a[i].size() * sizeof(real)) != 0)
      return false;
  return true;
}

void check_deterministic(const std::string& name, const std::vector<Shape>& shapes,
                         const std::function<Tensor(const std::vector<Tensor>&)>& f) {
  const Outputs one = with_threads(1, [&] { return run_op(shapes, f); });
  const Outputs two = with_threads(2, [&] { return run_op(shapes, f); });
  const Outputs two_again = with_threads(2, [&] { return run_op(shapes, f); });
  INFO(name);
  CHECK(bit_identical(one, two));
  CHECK(bit_identical(two, two_again));
}

using V = const std::vector<Tensor>&;

}  // namespace

TEST_CASE("determinism: the machine really runs 2 OpenMP threads here", "[determinism]") {
#ifdef _OPENMP
  const int n = with_threads(2, [] {
    int t = 0;
#pragma omp parallel
    {
#pragma omp single
      t = omp_get_num_threads();
    }
    return t;
  });
  CHECK(n == 2);
#else
  SUCCEED("built without OpenMP: every op is single-threaded");
#endif
}

TEST_CASE("determinism: conv2d at 1 and 2 threads (batch split and single-sample chunk split)", "[determinism]") {
  check_deterministic("conv2d batch 6", {{6, 16, 24, 20}, {16, 16, 3, 3}, {16}},
                      [](V x) { return conv2d(x[0], x[1], x[2], {1, 1}); });
  check_deterministic("conv2d batch 1 (two position chunks)", {{1, 32, 64, 80}, {8, 32, 3, 3}, {8}},
                      [](V x) { return conv2d(x[0], x[1], x[2], {1, 1}); });
  check_deterministic("conv2d direct 3x3, batch 20, W 115", {{20, 4, 19, 115}, {6, 4, 3, 3}, {6}},
                      [](V x) { return conv2d(x[0], x[1], x[2], {1, 1}); });
  check_deterministic("conv2d batch 20 stride 2", {{20, 4, 16, 12}, {6, 4, 3, 3}, {6}},
                      [](V x) { return conv2d(x[0], x[1], x[2], {2, 1}); });
}

TEST_CASE("determinism: conv1d and conv_transpose2d at 1 and 2 threads", "[determinism]") {
  check_deterministic("conv1d", {{6, 14, 1000}, {32, 14, 5}, {32}},
                      [](V x) { return conv1d(x[0], x[1], x[2], {1, 4, 2}); });
  check_deterministic("conv1d stride 2 (polyphase split), batch 20", {{20, 14, 250}, {32, 14, 5}, {32}},
                      [](V x) { return conv1d(x[0], x[1], x[2], {2, 2, 1}); });
  check_deterministic("conv1d k5 direct, batch 20", {{20, 8, 100}, {8, 8, 5}, {8}},
                      [](V x) { return conv1d(x[0], x[1], x[2], {1, 2, 1}); });
  check_deterministic("conv_transpose2d", {{5, 16, 12, 10}, {16, 8, 2, 2}, {8}},
                      [](V x) { return conv_transpose2d(x[0], x[1], x[2], {2, 0}); });
  check_deterministic("conv 1x1 batch 3", {{3, 16, 40, 30}, {8, 16, 1, 1}, {8}},
                      [](V x) { return conv2d(x[0], x[1], x[2]); });
}

TEST_CASE("determinism: max_pool2d, GRU, linear and matmul at 1 and 2 threads", "[determinism]") {
  check_deterministic("max_pool2d", {{4, 16, 48, 32}}, [](V x) { return max_pool2d(x[0], 2); });
  check_deterministic("gru", {{80, 12, 20}, {80, 64}, {192, 20}, {192, 64}, {192}, {192}},
                      [](V x) { return gru(x[0], x[1], x[2], x[3], x[4], x[5]); });
  check_deterministic("linear", {{700, 90}, {2100, 90}, {2100}}, [](V x) { return linear(x[0], x[1], x[2]); });
  check_deterministic("matmul batched", {{4, 60, 70}, {4, 70, 80}}, [](V x) { return matmul(x[0], x[1]); });
}

TEST_CASE("determinism: reductions, softmax, elementwise, losses and dropout at 1 and 2 threads", "[determinism]") {
  check_deterministic("sum", {{300, 500}}, [](V x) { return sum(x[0]); });
  check_deterministic("mean dim", {{300, 50, 20}}, [](V x) { return mean(x[0], 1); });
  check_deterministic("softmax", {{400, 200}}, [](V x) { return log_softmax(x[0], -1); });
  check_deterministic("mul+tanh", {{300, 400}, {300, 400}}, [](V x) { return choreo::tanh(mul(x[0], x[1])); });
  check_deterministic("geodesic", {{48, 192, 4}, {48, 192, 4}}, [](V x) { return geodesic_loss(x[0], x[1]); });
  check_deterministic("l1", {{300, 400}, {300, 400}}, [](V x) { return l1_loss(x[0], x[1]); });
  check_deterministic("dropout", {{300, 400}}, [](V x) {
    Generator g(3);
    return dropout(x[0], 0.3f, g, true);
  });
}
