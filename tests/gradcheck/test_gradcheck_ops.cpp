// Finite-difference gradient checks, one TEST_CASE per op of core/ops.h (double-precision build).
// Inputs are random; kinked ops get inputs away from their kinks so central differences are valid.
#include <cmath>

#include "tests/gradcheck/gradcheck.h"

using namespace choreo;
using namespace choreo::test;

namespace {
Generator& gen() {
  static Generator g(2024);
  return g;
}
using V = const std::vector<Tensor>&;
}  // namespace

// ---- elementwise ---------------------------------------------------------------------------------
TEST_CASE("gradcheck add same shape", "[gradcheck]") {
  gradcheck("add", [](V x) { return add(x[0], x[1]); }, {randn({3, 4}, gen()), randn({3, 4}, gen())});
}
TEST_CASE("gradcheck add broadcast", "[gradcheck]") {
  gradcheck("add", [](V x) { return add(x[0], x[1]); }, {randn({2, 3, 4}, gen()), randn({3, 1}, gen())});
  gradcheck("add", [](V x) { return add(x[0], x[1]); }, {randn({4}, gen()), randn({2, 3, 1}, gen())});
}
TEST_CASE("gradcheck sub broadcast", "[gradcheck]") {
  gradcheck("sub", [](V x) { return sub(x[0], x[1]); }, {randn({2, 1, 4}, gen()), randn({3, 4}, gen())});
}
TEST_CASE("gradcheck mul broadcast", "[gradcheck]") {
  gradcheck("mul", [](V x) { return mul(x[0], x[1]); }, {randn({2, 3, 4}, gen()), randn({1, 3, 1}, gen())});
  gradcheck("mul self", [](V x) { return mul(x[0], x[0]); }, {randn({5}, gen())});
}
TEST_CASE("gradcheck div broadcast", "[gradcheck]") {
  gradcheck("div", [](V x) { return div(x[0], x[1]); },
            {randn({2, 3, 4}, gen()), away_from_zero(randn({4}, gen(), 0.3), 0.7)});
}
TEST_CASE("gradcheck add_scalar", "[gradcheck]") {
  gradcheck("add_scalar", [](V x) { return add_scalar(x[0], 2.5); }, {randn({3, 2}, gen())});
}
TEST_CASE("gradcheck mul_scalar", "[gradcheck]") {
  gradcheck("mul_scalar", [](V x) { return mul_scalar(x[0], -1.75); }, {randn({3, 2}, gen())});
}
TEST_CASE("gradcheck neg", "[gradcheck]") {
  gradcheck("neg", [](V x) { return neg(x[0]); }, {randn({3, 2}, gen())});
}
TEST_CASE("gradcheck relu", "[gradcheck]") {
  gradcheck("relu", [](V x) { return relu(x[0]); }, {away_from_zero(randn({4, 5}, gen()), 0.05)});
}
TEST_CASE("gradcheck sigmoid", "[gradcheck]") {
  gradcheck("sigmoid", [](V x) { return sigmoid(x[0]); }, {randn({4, 5}, gen(), 3.0)});
}
TEST_CASE("gradcheck tanh", "[gradcheck]") {
  gradcheck("tanh", [](V x) { return choreo::tanh(x[0]); }, {randn({4, 5}, gen(), 2.0)});
}
TEST_CASE("gradcheck exp", "[gradcheck]") {
  gradcheck("exp", [](V x) { return choreo::exp(x[0]); }, {randn({4, 5}, gen())});
}
TEST_CASE("gradcheck log", "[gradcheck]") {
  gradcheck("log", [](V x) { return choreo::log(x[0]); }, {randu({4, 5}, gen(), 0.2, 3.0)});
}
TEST_CASE("gradcheck sqrt", "[gradcheck]") {
  gradcheck("sqrt", [](V x) { return choreo::sqrt(x[0]); }, {randu({4, 5}, gen(), 0.2, 3.0)});
}
TEST_CASE("gradcheck square", "[gradcheck]") {
  gradcheck("square", [](V x) { return square(x[0]); }, {randn({4, 5}, gen())});
}
TEST_CASE("gradcheck abs", "[gradcheck]") {
  gradcheck("abs", [](V x) { return choreo::abs(x[0]); }, {away_from_zero(randn({4, 5}, gen()), 0.05)});
}
TEST_CASE("gradcheck dropout fixed mask", "[gradcheck]") {
  // A fresh generator with the same seed inside f: every evaluation uses the same mask.
  auto f = [](V x) {
    Generator g(99);
    return dropout(x[0], 0.4, g, true);
  };
  gradcheck("dropout", f, {randn({6, 7}, gen())});
}

// ---- linear algebra ---------------------------------------------------------------------------------
TEST_CASE("gradcheck matmul", "[gradcheck]") {
  gradcheck("matmul", [](V x) { return matmul(x[0], x[1]); }, {randn({3, 4}, gen()), randn({4, 5}, gen())});
}
TEST_CASE("gradcheck matmul batched", "[gradcheck]") {
  gradcheck("matmul batched", [](V x) { return matmul(x[0], x[1]); },
            {randn({2, 3, 4}, gen()), randn({2, 4, 2}, gen())});
}
TEST_CASE("gradcheck linear", "[gradcheck]") {
  gradcheck("linear", [](V x) { return linear(x[0], x[1], x[2]); },
            {randn({2, 3, 5}, gen()), randn({4, 5}, gen()), randn({4}, gen())});
  gradcheck("linear no bias", [](V x) { return linear(x[0], x[1], Tensor()); },
            {randn({3, 5}, gen()), randn({2, 5}, gen())});
}

// ---- reductions ----------------------------------------------------------------------------------
TEST_CASE("gradcheck sum all", "[gradcheck]") {
  gradcheck("sum", [](V x) { return sum(x[0]); }, {randn({3, 4, 2}, gen())});
}
TEST_CASE("gradcheck sum dim", "[gradcheck]") {
  for (int d : {0, 1, -1})
    for (bool keep : {false, true})
      gradcheck("sum dim " + std::to_string(d), [d, keep](V x) { return sum(x[0], d, keep); },
                {randn({3, 4, 2}, gen())});
}
TEST_CASE("gradcheck mean all", "[gradcheck]") {
  gradcheck("mean", [](V x) { return mean(x[0]); }, {randn({3, 4, 2}, gen())});
}
TEST_CASE("gradcheck mean dim", "[gradcheck]") {
  for (int d : {0, 1, 2})
    gradcheck("mean dim " + std::to_string(d), [d](V x) { return mean(x[0], d, d == 1); }, {randn({3, 4, 2}, gen())});
}
TEST_CASE("gradcheck softmax", "[gradcheck]") {
  gradcheck("softmax -1", [](V x) { return softmax(x[0], -1); }, {randn({3, 5}, gen(), 2.0)});
  gradcheck("softmax 0", [](V x) { return softmax(x[0], 0); }, {randn({3, 2, 4}, gen(), 2.0)});
}
TEST_CASE("gradcheck log_softmax", "[gradcheck]") {
  gradcheck("log_softmax -1", [](V x) { return log_softmax(x[0], -1); }, {randn({3, 5}, gen(), 2.0)});
  gradcheck("log_softmax 1", [](V x) { return log_softmax(x[0], 1); }, {randn({2, 3, 4}, gen(), 2.0)});
}

// ---- shape ops ----------------------------------------------------------------------------------
TEST_CASE("gradcheck embedding", "[gradcheck]") {
  // Index 2 appears twice: its row must receive both gradients.
  gradcheck("embedding", [](V x) { return embedding(x[0], {2, 0, 2, 4, 1, 3}, Shape{2, 3}); },
            {randn({5, 3}, gen())});
}
TEST_CASE("gradcheck concat", "[gradcheck]") {
  gradcheck("concat dim 1", [](V x) { return concat({x[0], x[1], x[2]}, 1); },
            {randn({2, 3, 2}, gen()), randn({2, 1, 2}, gen()), randn({2, 2, 2}, gen())});
  gradcheck("concat dim 0", [](V x) { return concat({x[0], x[1]}, 0); }, {randn({1, 3}, gen()), randn({2, 3}, gen())});
}
TEST_CASE("gradcheck slice", "[gradcheck]") {
  gradcheck("slice", [](V x) { return slice(x[0], 1, 1, 3); }, {randn({2, 4, 3}, gen())});
  gradcheck("slice last", [](V x) { return slice(x[0], -1, 0, 2); }, {randn({2, 4, 3}, gen())});
}
TEST_CASE("gradcheck pad", "[gradcheck]") {
  gradcheck("pad", [](V x) { return pad(x[0], 2, 1, 2, 0.5); }, {randn({2, 3, 2}, gen())});
}
TEST_CASE("gradcheck reshape", "[gradcheck]") {
  gradcheck("reshape", [](V x) { return reshape(x[0], Shape{4, 6}); }, {randn({2, 3, 4}, gen())});
}
TEST_CASE("gradcheck transpose", "[gradcheck]") {
  gradcheck("transpose 0 2", [](V x) { return transpose(x[0], 0, 2); }, {randn({2, 3, 4}, gen())});
  gradcheck("transpose 1 3", [](V x) { return transpose(x[0], 1, 3); }, {randn({2, 3, 2, 4}, gen())});
}

// ---- convolutions and pooling ---------------------------------------------------------------------
TEST_CASE("gradcheck conv1d", "[gradcheck]") {
  gradcheck("conv1d", [](V x) { return conv1d(x[0], x[1], x[2]); },
            {randn({2, 3, 9}, gen()), randn({4, 3, 3}, gen()), randn({4}, gen())});
}
TEST_CASE("gradcheck conv1d stride 2 pad 1", "[gradcheck]") {
  gradcheck("conv1d s2 p1", [](V x) { return conv1d(x[0], x[1], x[2], {2, 1, 1}); },
            {randn({2, 3, 10}, gen()), randn({2, 3, 4}, gen()), randn({2}, gen())});
}
TEST_CASE("gradcheck conv1d dilation 2 pad 2 no bias", "[gradcheck]") {
  gradcheck("conv1d d2 p2", [](V x) { return conv1d(x[0], x[1], Tensor(), {1, 2, 2}); },
            {randn({2, 2, 8}, gen()), randn({3, 2, 3}, gen())});
}
TEST_CASE("gradcheck conv2d", "[gradcheck]") {
  gradcheck("conv2d", [](V x) { return conv2d(x[0], x[1], x[2]); },
            {randn({2, 2, 5, 4}, gen()), randn({3, 2, 3, 2}, gen()), randn({3}, gen())});
}
TEST_CASE("gradcheck conv2d stride 2 pad 1", "[gradcheck]") {
  gradcheck("conv2d s2 p1", [](V x) { return conv2d(x[0], x[1], x[2], {2, 1}); },
            {randn({2, 2, 6, 5}, gen()), randn({3, 2, 3, 3}, gen()), randn({3}, gen())});
}
TEST_CASE("gradcheck conv2d 1x1", "[gradcheck]") {
  gradcheck("conv2d 1x1", [](V x) { return conv2d(x[0], x[1], x[2]); },
            {randn({2, 3, 3, 4}, gen()), randn({2, 3, 1, 1}, gen()), randn({2}, gen())});
}
TEST_CASE("gradcheck conv1d with fused relu", "[gradcheck]") {
  Conv1dArgs a;
  a.stride = 2, a.padding = 1, a.relu = true;
  gradcheck("conv1d s2 p1 relu", [a](V x) { return conv1d(x[0], x[1], x[2], a); },
            {randn({2, 3, 10}, gen()), randn({4, 3, 4}, gen()), randn({4}, gen())});
}
TEST_CASE("gradcheck conv2d with fused relu", "[gradcheck]") {
  Conv2dArgs a;
  a.padding = 1, a.relu = true;
  gradcheck("conv2d p1 relu", [a](V x) { return conv2d(x[0], x[1], x[2], a); },
            {randn({2, 2, 5, 4}, gen()), randn({3, 2, 3, 3}, gen()), randn({3}, gen())});
}
TEST_CASE("gradcheck conv_transpose2d kernel 2 stride 2", "[gradcheck]") {
  gradcheck("conv_transpose2d k2 s2", [](V x) { return conv_transpose2d(x[0], x[1], x[2], {2, 0}); },
            {randn({2, 3, 3, 2}, gen()), randn({3, 2, 2, 2}, gen()), randn({2}, gen())});
}
TEST_CASE("gradcheck conv_transpose2d kernel 3 stride 2 pad 1", "[gradcheck]") {
  gradcheck("conv_transpose2d k3 s2 p1", [](V x) { return conv_transpose2d(x[0], x[1], x[2], {2, 1}); },
            {randn({1, 2, 3, 3}, gen()), randn({2, 3, 3, 3}, gen()), randn({3}, gen())});
}
TEST_CASE("gradcheck conv_transpose2d stride 1 no bias", "[gradcheck]") {
  gradcheck("conv_transpose2d s1", [](V x) { return conv_transpose2d(x[0], x[1], Tensor(), {1, 1}); },
            {randn({2, 2, 3, 4}, gen()), randn({2, 2, 3, 3}, gen())});
}

namespace {
// Distinct values (a shuffled ramp plus small noise) so no pooling window has a near-tie.
Tensor distinct_values(const Shape& s) {
  Tensor t = Tensor::empty(s);
  std::vector<int> perm = randperm(static_cast<int>(t.numel()), gen());
  for (index_t i = 0; i < t.numel(); ++i) t.data()[i] = 0.1 * perm[static_cast<size_t>(i)] - 1.0;
  return t;
}
}  // namespace

TEST_CASE("gradcheck max_pool2d", "[gradcheck]") {
  gradcheck("max_pool2d 2", [](V x) { return max_pool2d(x[0], 2); }, {distinct_values({2, 2, 4, 5})});
}
TEST_CASE("gradcheck max_pool2d overlapping kernel 3 stride 2", "[gradcheck]") {
  gradcheck("max_pool2d 3/2", [](V x) { return max_pool2d(x[0], 3, 2); }, {distinct_values({1, 2, 5, 7})});
}

// ---- recurrent ----------------------------------------------------------------------------------
TEST_CASE("gradcheck gru", "[gradcheck]") {
  const index_t N = 2, T = 4, I = 3, Hd = 3;
  gradcheck("gru", [](V x) { return gru(x[0], x[1], x[2], x[3], x[4], x[5]); },
            {randn({N, T, I}, gen()), randn({N, Hd}, gen(), 0.5), randn({3 * Hd, I}, gen(), 0.6),
             randn({3 * Hd, Hd}, gen(), 0.6), randn({3 * Hd}, gen(), 0.5), randn({3 * Hd}, gen(), 0.5)});
}
TEST_CASE("gradcheck gru zero h0 no biases", "[gradcheck]") {
  gradcheck("gru no h0", [](V x) { return gru(x[0], Tensor(), x[1], x[2], Tensor(), Tensor()); },
            {randn({3, 3, 2}, gen()), randn({6, 2}, gen(), 0.6), randn({6, 2}, gen(), 0.6)});
}

// ---- losses -------------------------------------------------------------------------------------
TEST_CASE("gradcheck nll_loss with masking", "[gradcheck]") {
  gradcheck("nll_loss", [](V x) { return nll_loss(x[0], {1, -100, 3, 0, -100}); }, {randn({5, 4}, gen())});
  gradcheck("nll_loss ignore 2", [](V x) { return nll_loss(x[0], {2, 1, 2}, 2); }, {randn({3, 4}, gen())});
}
TEST_CASE("gradcheck cross_entropy with masking", "[gradcheck]") {
  gradcheck("cross_entropy", [](V x) { return cross_entropy(x[0], {1, -100, 3, 0}); }, {randn({4, 5}, gen(), 2.0)});
}
TEST_CASE("gradcheck l1_loss", "[gradcheck]") {
  Tensor t = randn({3, 4}, gen());
  Tensor p = add(t, away_from_zero(randn({3, 4}, gen()), 0.05));
  gradcheck("l1_loss", [](V x) { return l1_loss(x[0], x[1]); }, {p, t});
}
TEST_CASE("gradcheck mse_loss", "[gradcheck]") {
  gradcheck("mse_loss", [](V x) { return mse_loss(x[0], x[1]); }, {randn({3, 4}, gen()), randn({3, 4}, gen())});
}

namespace {
void quat_mul(const real* a, const real* b, real* o) {
  o[0] = a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3];
  o[1] = a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2];
  o[2] = a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1];
  o[3] = a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0];
}
// Unit target quaternions, and predictions = target ⊗ (rotation by `angle` about a random axis),
// scaled by a random norm (and a random sign for the double cover) so normalisation is exercised.
void rotation_pair(index_t Q, double angle, Tensor& pred, Tensor& target) {
  target = randn({Q, 4}, gen());
  pred = Tensor::empty({Q, 4});
  for (index_t q = 0; q < Q; ++q) {
    real* t = target.data() + 4 * q;
    const double n = std::sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2] + t[3] * t[3]);
    for (int j = 0; j < 4; ++j) t[j] /= n;
    double ax[3] = {gen().normal(), gen().normal(), gen().normal()};
    const double an = std::sqrt(ax[0] * ax[0] + ax[1] * ax[1] + ax[2] * ax[2]);
    const real d[4] = {std::cos(angle / 2), std::sin(angle / 2) * ax[0] / an, std::sin(angle / 2) * ax[1] / an,
                       std::sin(angle / 2) * ax[2] / an};
    quat_mul(t, d, pred.data() + 4 * q);
    const double scale = (0.5 + gen().uniform()) * (q % 2 ? -1 : 1);
    for (int j = 0; j < 4; ++j) pred.data()[4 * q + j] *= scale;
  }
}
}  // namespace

TEST_CASE("gradcheck geodesic random rotations", "[gradcheck]") {
  gradcheck("geodesic sum", [](V x) { return geodesic_loss(x[0], x[1]); },
            {randn({2, 3, 4}, gen()), randn({2, 3, 4}, gen())});
  Tensor p, t;
  rotation_pair(5, 1.0, p, t);
  gradcheck("geodesic mean", [](V x) { return geodesic_loss(x[0], x[1], Reduction::Mean); }, {p, t});
}
TEST_CASE("gradcheck geodesic near zero angle", "[gradcheck]") {
  Tensor p, t;
  rotation_pair(6, 1e-2, p, t);
  gradcheck("geodesic near 0", [](V x) { return geodesic_loss(x[0], x[1]); }, {p, t}, {1e-7, 1e-6, 1e-4});
}
TEST_CASE("gradcheck geodesic near pi", "[gradcheck]") {
  Tensor p, t;
  rotation_pair(6, M_PI - 1e-2, p, t);
  gradcheck("geodesic near pi", [](V x) { return geodesic_loss(x[0], x[1]); }, {p, t}, {1e-7, 1e-6, 1e-4});
}
TEST_CASE("gradcheck geodesic gradient is finite at exactly zero angle", "[gradcheck]") {
  Tensor p, t;
  rotation_pair(4, 0.0, p, t);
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

// ---- the harness itself ----------------------------------------------------------------------------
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
  const GradcheckResult r = compare_gradients(wrong_cube, {away_from_zero(randn({6}, gen()), 0.1)});
  CHECK(r.checked == 6);
  CHECK(r.bad == 6);
  CHECK(r.graph_freed);
}
