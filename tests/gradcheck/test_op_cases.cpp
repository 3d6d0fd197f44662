// The op-case table's double-precision modes (benchmarks/op_cases.h), one TEST_CASE per row: every
// gradcheck row against central differences, every composed row's fused op against its composition.
// Beside them, what is not a row: the geodesic loss at exactly zero angle (a kink, where central
// differences do not apply) and the checks themselves catching a wrong derivative or composition.
#include <cmath>

#include "benchmarks/op_cases.h"
#include "tests/gradcheck/gradcheck.h"
#include "tests/support/op_case_tests.h"

using namespace choreo;
using namespace choreo::test;
using opcases::OpCase;

namespace {

void run_gradcheck(const OpCase& row) {
  gradcheck(row.name, row.op, opcases::make_inputs(row, 2024), row.tol.gradcheck);
}
void run_composed(const OpCase& row) { CHECK(opcases::check_composed(row, 77) == ""); }

const int gradcheck_rows [[maybe_unused]] =
    register_op_case_tests(opcases::kGradcheck, "gradcheck ", "[gradcheck]", run_gradcheck);
const int composed_rows [[maybe_unused]] =
    register_op_case_tests(opcases::kComposed, "fused vs composed ", "[fused]", run_composed);

using V = const std::vector<Tensor>&;

}  // namespace

TEST_CASE("gradcheck geodesic gradient is finite at exactly zero angle", "[gradcheck]") {
  Generator gen(2024);
  Tensor p = Tensor::empty({4, 4}), t = Tensor::empty({4, 4});
  opcases::rotation_pairs(p, t, 0.0, gen);
  p = t.detach();  // bit-identical rotation: the relative rotation's vector part is exactly 0
  p.set_requires_grad(true);
  t.set_requires_grad(true);
  Tensor loss = geodesic_loss(p, t);
  CHECK(loss.item() == Approx(0).margin(1e-12));
  loss.backward();
  for (index_t i = 0; i < p.numel(); ++i) {
    CHECK(std::isfinite(p.grad()[i]));
    CHECK(std::isfinite(t.grad()[i]));
  }
  // Along any direction the one-sided slope is bounded by 2 (θ ≈ 2|δ|): the kink is a cone, not a pole.
  Tensor p2 = p.detach();
  p2.data()[1] += 1e-6;
  Tensor l2;
  {
    NoGradGuard ng;
    l2 = geodesic_loss(p2, t.detach());
  }
  CHECK(l2.item() > 0);
  CHECK(l2.item() / 1e-6 < 2.0 * 1.01);
}

TEST_CASE("gradcheck harness catches a wrong derivative", "[gradcheck]") {
  // y = x³ with the derivative deliberately off by a factor (2x² instead of 3x²).
  auto wrong_cube = [](V x) {
    Tensor a = x[0];
    Tensor y = Tensor::empty(a.shape());
    for (index_t i = 0; i < a.numel(); ++i) y.data()[i] = a.data()[i] * a.data()[i] * a.data()[i];
    return record(y, "wrong_cube", {a}, [a](TensorImpl& o) {
      real* g = grad_of(a);
      for (index_t i = 0; i < a.numel(); ++i) g[i] += o.grad.data()[i] * 2 * a.data()[i] * a.data()[i];
    });
  };
  Generator gen(1);
  Tensor x = Tensor::empty({6});
  opcases::away_from_zero({6}, 0.1).fill(x, gen);
  const GradcheckResult r = compare_gradients(wrong_cube, {x});
  CHECK(r.checked == 6);
  CHECK(r.bad == 6);
  CHECK(r.graph_freed);
}

TEST_CASE("fused vs composed check catches a composition that drops the bias", "[fused]") {
  OpCase row = opcases::find_op_case("conv2d s2 p1 relu");
  REQUIRE(opcases::check_composed(row, 77) == "");
  row.composed = [](V x) { return relu(conv2d(x[0], x[1], Tensor(), {2, 1})); };
  const std::string err = opcases::check_composed(row, 77);
  CHECK(err.find("output") != std::string::npos);
  CHECK(err.find("dbias") != std::string::npos);
}
