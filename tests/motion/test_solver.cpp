// The skeleton solver and its FK check: forward kinematics of a known motion, then every real
// capture solved (bounded FK error, constant bones, unit and sign-continuous quaternions), and a
// rigidly moved real pose giving constant local rotations.
#include <catch2/catch.hpp>

#include <Eigen/Geometry>
#include <filesystem>

#include "motion/metrics.h"
#include "motion/quat.h"
#include "motion/solver.h"
#include "tests/motion/procedural.h"
#include "tests/support/shared_data.h"

using namespace choreo::motion;

TEST_CASE("solver: forward kinematics composes offsets through parent rotations") {
  Motion m = choreo::test::procedural_dance(1);
  for (int j = 0; j < m.joints(); ++j) m.q(0, j) = Eigen::Quaterniond::Identity();
  m.q(0, kLThigh) = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()));
  const auto p = forward_kinematics(m, 0);
  // The hip rotation turns the thigh's child offset (0, 0, -400) about +Y by 90 deg to (-400, 0, 0).
  CHECK((p[kLShank] - (p[kLThigh] + Eigen::Vector3d(-400, 0, 0))).norm() < 1e-9);
  CHECK((p[kLThigh] - (m.root_pos[0] + Eigen::Vector3d(0, 85, 0))).norm() < 1e-9);
}

TEST_CASE("solver: every capture converts with bounded FK error and constant bones (real data)") {
  const std::string dir = choreo::test::shared_path("choreonet/raw_c3d");
  int captures = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().extension() != ".c3d") continue;
    INFO(e.path());
    const SolvedCapture s = solve_c3d(e.path().string());
    ++captures;
    const Motion& m = s.motion;
    REQUIRE(m.joints() == kJointCount);
    CHECK(m.fps == Approx(80));
    // FK error bound: mean per joint under 80 mm in every capture (the toe markers move against the
    // ankle markers by several cm in this data), under 20 mm over all joints; the root exact.
    double all = 0;
    for (int j = 0; j < kJointCount; ++j) {
      CHECK(s.fk_error[static_cast<size_t>(j)].mean_mm < 80);
      all += s.fk_error[static_cast<size_t>(j)].mean_mm / kJointCount;
    }
    CHECK(all < 20);
    CHECK(s.fk_error[kHips].max_mm < 1e-6);
    // Bones of the solved skeleton are constant; the marker-derived ones are not.
    const auto fk = forward_kinematics_all(m);
    CHECK(bone_length_constancy(m.skeleton, fk, m.frames()).max_relative_std < 1e-9);
    CHECK(bone_length_constancy(m.skeleton, s.centres.pos, m.frames()).max_relative_std > 1e-3);
    // Unit quaternions, no sign flips between frames.
    int flips = 0;
    for (int f = 0; f < m.frames(); ++f)
      for (int j = 0; j < kJointCount; ++j) {
        REQUIRE(std::abs(m.q(f, j).norm() - 1) < 1e-9);
        if (f > 0 && m.q(f, j).dot(m.q(f - 1, j)) < 0) ++flips;
      }
    CHECK(flips == 0);
  }
  CHECK(captures == 31);
}

TEST_CASE("solver: a rigidly moved real pose gives constant local rotations (real data)") {
  const C3dFile c = read_c3d(choreo::test::shared_path("choreonet/raw_c3d/14.c3d"));
  const MarkerData real = extract_markers(c);
  MarkerData d = real;
  d.frames = 60;
  d.pos.resize(static_cast<size_t>(60) * kMarkerCount);
  d.seen.assign(d.pos.size(), 1);
  for (int f = 0; f < 60; ++f) {
    const Eigen::AngleAxisd R(0.02 * f, Eigen::Vector3d::UnitZ());
    for (int k = 0; k < kMarkerCount; ++k) d.at(f, k) = R * real.at(1000, k) + Eigen::Vector3d(5.0 * f, 0, 0);
  }
  const SolvedCapture s = solve_markers(d);
  for (int f = 1; f < 60; ++f) {
    for (int j = 1; j < kJointCount; ++j) CHECK(geodesic(s.motion.q(f, j), s.motion.q(0, j)) < 1e-6);
    CHECK(geodesic(s.motion.q(f, 0), Eigen::Quaterniond(Eigen::AngleAxisd(0.02 * f, Eigen::Vector3d::UnitZ())) * s.motion.q(0, 0)) < 1e-6);
  }
  for (int j = 0; j < kJointCount; ++j) CHECK(s.fk_error[static_cast<size_t>(j)].max_mm < 1e-6);
}
