// The one finite-difference gradient-check harness (double-precision build: real == double).
//
// gradcheck(f, inputs) evaluates out = f(inputs), seeds backward with a random upstream gradient u of
// out's shape, and compares every input element's analytical gradient d<u, f>/dx_i with the central
// difference (<u, f(x + eps e_i)> − <u, f(x − eps e_i)>) / 2eps. A mismatch beyond
// atol + rtol·max(|analytic|, |numeric|) fails the test, naming the input, the element and both values.
#pragma once
#include <catch2/catch.hpp>

#include <cmath>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "benchmarks/op_cases.h"
#include "core/autograd.h"
#include "core/ops.h"
#include "core/rng.h"
#include "core/tensor.h"

namespace choreo::test {

static_assert(sizeof(real) == sizeof(double), "gradient checks run in the double-precision build");

using opcases::OpFn;
using Tolerance = opcases::FiniteDifference;  // the table's per-row gradcheck tolerance

inline double dot(const Tensor& a, const Tensor& b) {
  double s = 0;
  for (index_t i = 0; i < a.numel(); ++i) s += double(a.data()[i]) * b.data()[i];
  return s;
}

struct GradcheckResult {
  int checked = 0, bad = 0;
  bool graph_freed = false;
  std::string first_bad;  // "input k [shape] element i: analytic a vs numeric n"
};

// The comparison itself, without reporting (so the harness can be tested on a wrong derivative).
inline GradcheckResult compare_gradients(const OpFn& f, std::vector<Tensor> inputs, Tolerance tol = {},
                                         std::uint64_t seed = 12345) {
  GradcheckResult res;
  // Fresh leaves that require grad, so nothing outside the check accumulates into them.
  for (Tensor& x : inputs) {
    x = x.detach();
    x.set_requires_grad(true);
  }
  const long nodes_before = live_nodes();
  Tensor out = f(inputs);
  if (!out.requires_grad()) return res;
  Generator gen(seed);
  Tensor upstream = Tensor::empty(out.shape());
  fill_normal(upstream, 0, 1, gen);
  out.backward(upstream);
  res.graph_freed = live_nodes() == nodes_before;

  int bad = 0, checked = 0;
  std::ostringstream first_bad;
  for (size_t k = 0; k < inputs.size(); ++k) {
    Tensor analytic = inputs[k].grad_tensor();
    Tensor x = inputs[k];
    for (index_t i = 0; i < x.numel(); ++i) {
      real* xi = x.data() + i;
      const real saved = *xi;
      double plus, minus;
      {
        NoGradGuard ng;
        *xi = static_cast<real>(saved + tol.eps);
        plus = dot(f(inputs), upstream);
        *xi = static_cast<real>(saved - tol.eps);
        minus = dot(f(inputs), upstream);
      }
      *xi = saved;
      const double num = (plus - minus) / (2 * tol.eps);
      const double ana = analytic.data()[i];
      ++checked;
      const double lim = tol.atol + tol.rtol * std::max(std::abs(ana), std::abs(num));
      if (!std::isfinite(ana) || !(std::abs(ana - num) <= lim)) {
        if (bad == 0)
          first_bad << "input " << k << " " << x.shape().str() << " element " << i << ": analytic " << ana
                    << " vs numeric " << num;
        ++bad;
      }
    }
  }
  res.checked = checked;
  res.bad = bad;
  res.first_bad = first_bad.str();
  return res;
}

// Runs the check and reports through Catch; returns the number of mismatching elements.
inline int gradcheck(const std::string& name, const OpFn& f, std::vector<Tensor> inputs, Tolerance tol = {},
                     std::uint64_t seed = 12345) {
  const GradcheckResult r = compare_gradients(f, std::move(inputs), tol, seed);
  INFO(name << ": " << r.bad << " of " << r.checked << " gradient elements mismatch; first: " << r.first_bad);
  CHECK(r.checked > 0);
  CHECK(r.bad == 0);
  CHECK(r.graph_freed);
  return r.bad;
}

}  // namespace choreo::test
