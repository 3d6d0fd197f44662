// The op-case table's float modes (benchmarks/op_cases.h), one TEST_CASE per row: every kernel row's
// fast kernels against their plain references, every determinism row's op and gradients bit for bit at
// 1 and 2 OpenMP threads. Beside them, what is not a row: that 2 threads really run here, and the
// checks themselves catching a wrong kernel and a thread-dependent result.
#include <catch2/catch.hpp>
#include <cstring>

#include "benchmarks/op_cases.h"
#include "core/autograd.h"
#include "core/ops.h"
#include "tests/core/test_ops_util.h"
#include "tests/support/op_case_tests.h"

using namespace choreo;
using namespace choreo::test;
using opcases::OpCase;

namespace {

using Outputs = std::vector<std::vector<real>>;

// The row's op forward and backward (a seeded upstream gradient): its output and every input's gradient.
Outputs run_with_gradients(const OpCase& row) {
  std::vector<Tensor> xs = opcases::make_inputs(row, 31);
  for (Tensor& x : xs) x.set_requires_grad(true);
  Tensor y = row.op(xs);
  Outputs out{y.to_vector()};
  Generator g(32);
  Tensor upstream = Tensor::empty(y.shape());
  fill_normal(upstream, 0, 1, g);
  y.backward(upstream);
  for (Tensor& x : xs) out.push_back(x.grad_tensor().to_vector());
  return out;
}

bool bit_identical(const Outputs& a, const Outputs& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i)
    if (a[i].size() != b[i].size() || std::memcmp(a[i].data(), b[i].data(), a[i].size() * sizeof(real)) != 0)
      return false;
  return true;
}

// Same at 1 and 2 threads, and at 2 threads twice.
void check_deterministic(const OpCase& row) {
  const Outputs one = with_threads(1, [&] { return run_with_gradients(row); });
  const Outputs two = with_threads(2, [&] { return run_with_gradients(row); });
  const Outputs two_again = with_threads(2, [&] { return run_with_gradients(row); });
  CHECK(bit_identical(one, two));
  CHECK(bit_identical(two, two_again));
}

void run_kernel_check(const OpCase& row) { CHECK(opcases::check_kernels(row) == ""); }

const int kernel_rows [[maybe_unused]] =
    register_op_case_tests(opcases::kKernel, "kernels: ", "[kernels]", run_kernel_check);
const int determinism_rows [[maybe_unused]] =
    register_op_case_tests(opcases::kDeterminism, "determinism: ", "[determinism]", check_deterministic);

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

TEST_CASE("kernels: the check catches a backward that overwrites instead of adding, and a forward without bias",
          "[kernels]") {
  OpCase row = opcases::find_op_case("conv2d 2x32x24x16 3x3 pad 1");
  REQUIRE(opcases::check_kernels(row) == "");
  opcases::Kernels& k = row.kernels;
  const opcases::KernelFn backward = k.backward;
  k.backward = [backward](const opcases::KernelBuffers& b) {
    if (b.grad[1]) std::fill(b.grad[1], b.grad[1] + b.shape[1].numel(), real(0));  // drops what dweight held
    backward(b);
  };
  CHECK(opcases::check_kernels(row).find("dweight:") != std::string::npos);
  const opcases::KernelFn forward = k.forward;
  k.forward = [forward](const opcases::KernelBuffers& b) {
    opcases::KernelBuffers no_bias = b;
    no_bias.n = 2;
    forward(no_bias);
  };
  CHECK(opcases::check_kernels(row, false).find("forward:") != std::string::npos);
}

TEST_CASE("determinism: the comparison catches a result that depends on the thread count", "[determinism]") {
#ifdef _OPENMP
  OpCase row = opcases::find_op_case("sum 300x500");
  row.op = [](const std::vector<Tensor>& x) { return mul_scalar(sum(x[0]), real(omp_get_max_threads())); };
  const Outputs one = with_threads(1, [&] { return run_with_gradients(row); });
  const Outputs two = with_threads(2, [&] { return run_with_gradients(row); });
  CHECK_FALSE(bit_identical(one, two));
#else
  SUCCEED("built without OpenMP: there is only one thread count");
#endif
}
