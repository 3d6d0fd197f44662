// Helpers for the golden-parity tests: open a file of tests/golden/ (written by tools/make_golden.py)
// and compare tensors scale-aware: |a − b| ≤ tol · max(1, |b|) elementwise.
#pragma once
#include <catch2/catch.hpp>

#include <cmath>
#include <string>

#include "core/safetensors.h"
#include "tests/support/shared_data.h"

namespace choreo::test {

inline SafetensorsFile golden(const std::string& name) {
  return load_safetensors(source_dir() + "/tests/golden/" + name + ".safetensors");
}

// Fresh leaf copy of a golden tensor, optionally requiring grad.
inline Tensor leaf(const SafetensorsFile& f, const std::string& name, bool requires_grad = true) {
  Tensor t = f.at(name).detach();
  t.set_requires_grad(requires_grad);
  return t;
}

// Fails with the worst element's index and both values when out of tolerance.
inline void expect_close(const std::string& what, const Tensor& a, const Tensor& b, double tol = 1e-5) {
  INFO(what);
  REQUIRE(a.shape() == b.shape());
  double worst = 0;
  index_t at = -1;
  for (index_t i = 0; i < a.numel(); ++i) {
    const double x = a.data()[i], y = b.data()[i];
    const double err = std::abs(x - y) / std::max(1.0, std::abs(y));
    if (!(err <= worst)) {
      worst = err;
      at = i;
    }
  }
  INFO("worst scaled error " << worst << " at element " << at << ": choreo "
                             << (at >= 0 ? a.data()[at] : 0) << " vs torch " << (at >= 0 ? b.data()[at] : 0));
  CHECK(worst <= tol);
}

}  // namespace choreo::test
