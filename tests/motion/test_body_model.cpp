// Hip regressions, the chord construction and frames from axes.
#include <catch2/catch.hpp>

#include <Eigen/Geometry>
#include <cmath>

#include "motion/body_model.h"

using namespace choreo::motion;

TEST_CASE("body model: Harrington hip centre from pelvis width and depth") {
  const Eigen::Vector3d l = hip_centre_harrington(250, 150, 1), r = hip_centre_harrington(250, 150, -1);
  CHECK(l.x() == Approx(-0.24 * 150 - 9.9));
  CHECK(l.y() == Approx(0.33 * 250 + 7.3));
  CHECK(l.z() == Approx(-0.30 * 250 - 10.9));
  CHECK(r.y() == Approx(-l.y()));
  CHECK(r.x() == Approx(l.x()));
}

TEST_CASE("body model: Davis hip centre matches a hand computation") {
  // L = 900, ASIS distance 250, marker radius 7: C = 88.2, aa = 125, X_dis = 67.36.
  const Eigen::Vector3d h = hip_centre_davis(900, 250, 7, 1);
  const double C = 88.2, xd = 67.36;
  CHECK(h.x() == Approx(C * std::cos(0.5) * std::sin(0.314) - (xd + 7) * std::cos(0.314)));
  CHECK(h.y() == Approx(125 - C * std::sin(0.5)));
  CHECK(h.z() == Approx(-C * std::cos(0.5) * std::cos(0.314) - (xd + 7) * std::sin(0.314)));
  CHECK(h.x() < 0);   // behind the ASIS
  CHECK(h.z() < -50);  // well below it
}

TEST_CASE("body model: chord joint is at the offset, at a right angle, on the chosen side") {
  const Eigen::Vector3d P(0, 0, 400), M(60, 0, 0), W(120, 10, 200);
  Eigen::Vector3d J;
  REQUIRE(chord_joint(P, W, M, 55, false, J));
  CHECK((J - M).norm() == Approx(55));
  CHECK((P - J).dot(M - J) == Approx(0).margin(1e-6));
  CHECK(J.x() < M.x());  // away from W (which lies laterally, +x)
  Eigen::Vector3d J2;
  REQUIRE(chord_joint(P, W, M, 55, true, J2));
  CHECK(J2.x() > J.x());
  CHECK_FALSE(chord_joint(P, P, M, 55, true, J));  // W on the line: degenerate
}

TEST_CASE("body model: frames from axes are right-handed and orthonormal") {
  for (int p = 0; p < 3; ++p)
    for (int s = 0; s < 3; ++s) {
      if (p == s) continue;
      Eigen::Matrix3d R;
      REQUIRE(frame_from_axes(p, Eigen::Vector3d(1, 2, 3), s, Eigen::Vector3d(-1, 0.5, 2), R));
      CHECK((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() < 1e-12);
      CHECK(R.determinant() == Approx(1));
      CHECK((R.col(p) - Eigen::Vector3d(1, 2, 3).normalized()).norm() < 1e-12);
    }
  Eigen::Matrix3d R;
  CHECK_FALSE(frame_from_axes(0, Eigen::Vector3d(1, 0, 0), 1, Eigen::Vector3d(2, 0, 0), R));
}
