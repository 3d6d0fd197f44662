// The engine's differentiable forward kinematics (core/ops.h forward_kinematics) against the motion
// library's own FK on a dance: the same joint positions, so a foot-position loss through the op
// measures what the BVH shows. Its gradients are checked in the op table (benchmarks/op_cases.cpp).
#include <catch2/catch.hpp>

#include "core/ops.h"
#include "motion/skeleton.h"
#include "tests/motion/procedural.h"

using namespace choreo;

TEST_CASE("forward_kinematics (the engine op) gives the motion library's joint positions", "[motion]") {
  const motion::Motion m = choreo::test::procedural_dance(40);
  const int F = m.frames(), J = m.joints();
  Tensor q = Tensor::empty({F, J, 4}), root = Tensor::empty({F, 3}), off = Tensor::empty({J, 3});
  for (int f = 0; f < F; ++f) {
    for (int j = 0; j < J; ++j) {
      // Scaled by 3: the op normalises its rotations.
      const Eigen::Quaterniond& r = m.q(f, j);
      real* d = q.data() + (f * J + j) * 4;
      d[0] = static_cast<real>(3 * r.w()), d[1] = static_cast<real>(3 * r.x());
      d[2] = static_cast<real>(3 * r.y()), d[3] = static_cast<real>(3 * r.z());
    }
    for (int k = 0; k < 3; ++k) root.data()[f * 3 + k] = static_cast<real>(m.root_pos[static_cast<size_t>(f)][k]);
  }
  for (int j = 0; j < J; ++j)
    for (int k = 0; k < 3; ++k) off.data()[j * 3 + k] = static_cast<real>(m.skeleton.offsets[static_cast<size_t>(j)][k]);
  const Tensor p = forward_kinematics(q, root, off, m.skeleton.parents);
  REQUIRE(p.shape() == Shape({F, J, 3}));
  double worst = 0;
  for (int f = 0; f < F; ++f) {
    const auto want = motion::forward_kinematics(m, f);
    for (int j = 0; j < J; ++j)
      for (int k = 0; k < 3; ++k)
        worst = std::max(worst, std::abs(p.data()[(f * J + j) * 3 + k] - want[static_cast<size_t>(j)][k]));
  }
  INFO("worst difference " << worst << " mm");
  CHECK(worst < 1e-3);  // float arithmetic on positions of a few metres
  CHECK_THROWS_WITH(forward_kinematics(q, root, off, std::vector<int>(static_cast<size_t>(J), 0)),
                    Catch::Contains("joint 0 is the root"));
}
