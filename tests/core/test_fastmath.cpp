// core/fastmath.h against double-precision libm: dense grids over each function's range, the ends
// of every range reduction, and special values (±0, ±inf, NaN, huge and tiny arguments).
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>

#include "core/fastmath.h"

using namespace choreo;

namespace {
constexpr double kUlp = 5.96e-8;  // float's unit roundoff, 2⁻²⁴

// Worst relative error of f against want over n evenly spaced points in [lo, hi].
template <class F, class W>
double worst_rel(F f, W want, double lo, double hi, int n) {
  double worst = 0;
  for (int i = 0; i <= n; ++i) {
    const float x = static_cast<float>(lo + (hi - lo) * i / n);
    const double w = want(double(x));
    if (w == 0) continue;
    worst = std::max(worst, std::abs(double(f(x)) - w) / std::abs(w));
  }
  return worst;
}
}  // namespace

TEST_CASE("fastmath: exp of a non-positive argument is within a few ulp of libm down to -87", "[fastmath]") {
  const auto f = [](float y) { return fast::exp_nonpos_f(y); };
  const auto w = [](double y) { return std::exp(y); };
  CHECK(worst_rel(f, w, -87.0, 0.0, 400000) < 4 * kUlp);
  CHECK(worst_rel(f, w, -1e-3, 0.0, 10000) < 2 * kUlp);  // near 0, r tiny
  CHECK(fast::exp_nonpos_f(0.0f) == 1.0f);
  CHECK(fast::exp_nonpos_f(-0.0f) == 1.0f);
  // Below the clamp: a tiny normal float, not a subnormal, never negative or NaN.
  const float tiny = fast::exp_nonpos_f(-std::numeric_limits<float>::infinity());
  CHECK(tiny > 0.0f);
  CHECK(tiny < 2e-38f);
  CHECK(std::isnan(fast::exp_nonpos_f(std::numeric_limits<float>::quiet_NaN())));
}

TEST_CASE("fastmath: sigmoid is within a few ulp of libm over [-80, 80] and saturates cleanly", "[fastmath]") {
  const auto f = [](float x) { return static_cast<float>(fast::sigmoid(x)); };
  const auto w = [](double x) { return 1.0 / (1.0 + std::exp(-x)); };
  CHECK(worst_rel(f, w, -80.0, 80.0, 400000) < 4 * kUlp);
  CHECK(worst_rel(f, w, -1e-3, 1e-3, 10000) < 3 * kUlp);
  CHECK(fast::sigmoid(0.0f) == 0.5f);
  const float inf = std::numeric_limits<float>::infinity();
  CHECK(fast::sigmoid(inf) == 1.0f);
  CHECK(fast::sigmoid(-inf) >= 0.0f);
  CHECK(fast::sigmoid(-inf) < 2e-38f);
  CHECK(fast::sigmoid(1e30f) == 1.0f);
  CHECK(std::isnan(fast::sigmoid(std::numeric_limits<float>::quiet_NaN())));
}

TEST_CASE("fastmath: tanh is within a few ulp of libm on both sides of the 0.55 switch, odd, saturating", "[fastmath]") {
  const auto f = [](float x) { return static_cast<float>(fast::tanh(x)); };
  const auto w = [](double x) { return std::tanh(x); };
  CHECK(worst_rel(f, w, -20.0, 20.0, 400000) < 4 * kUlp);
  CHECK(worst_rel(f, w, 0.5, 0.6, 100000) < 4 * kUlp);     // around the switch
  CHECK(worst_rel(f, w, -1e-4, 1e-4, 10000) < 2 * kUlp);   // tiny: tanh x ≈ x
  for (float x : {1e-30f, 3e-8f, 0.3f, 0.55f, 2.0f, 9.0f}) {
    CHECK(fast::tanh(-x) == -fast::tanh(x));
  }
  CHECK(fast::tanh(1e-40f) == 1e-40f);  // subnormal in, itself out
  CHECK(std::signbit(fast::tanh(-0.0f)));
  const float inf = std::numeric_limits<float>::infinity();
  CHECK(fast::tanh(inf) == 1.0f);
  CHECK(fast::tanh(-inf) == -1.0f);
  CHECK(fast::tanh(50.0f) == 1.0f);
  CHECK(std::isnan(fast::tanh(std::numeric_limits<float>::quiet_NaN())));
}

TEST_CASE("fastmath: atan2 of non-negative arguments is within a few ulp over the quarter plane", "[fastmath]") {
  double worst = 0;
  for (int i = 0; i <= 4000; ++i) {
    const double a = 1.5707963267948966 * i / 4000;  // the angle, then a point at radius 0.7 on it
    const float y = static_cast<float>(0.7 * std::sin(a)), x = static_cast<float>(0.7 * std::cos(a));
    const double want = std::atan2(double(y), double(x));
    if (want > 0) worst = std::max(worst, std::abs(double(fast::atan2_nonneg(y, x)) - want) / want);
  }
  CHECK(worst < 4 * kUlp);
  CHECK(fast::atan2_nonneg(0.0f, 0.0f) == 0.0f);
  CHECK(fast::atan2_nonneg(0.0f, 3.0f) == 0.0f);
  CHECK(fast::atan2_nonneg(3.0f, 0.0f) == Approx(1.5707963f));
  CHECK(fast::atan2_nonneg(2.0f, 2.0f) == Approx(0.78539816f));
}
