// Gap filling: short gaps by cubic interpolation, long gaps from the rigid marker cluster (and
// reported), glitch rejection.
#include <catch2/catch.hpp>

#include <Eigen/Geometry>

#include "motion/markers.h"

using namespace choreo::motion;

namespace {
// A body moving rigidly: every marker at a fixed local point, the body translating and turning.
MarkerData rigid_body(int F) {
  MarkerData d;
  d.frames = F;
  d.rate_hz = 80;
  d.pos.resize(static_cast<size_t>(F) * kMarkerCount);
  d.seen.assign(d.pos.size(), 1);
  for (int f = 0; f < F; ++f) {
    const Eigen::AngleAxisd R(0.01 * f, Eigen::Vector3d(0.2, 0.3, 1).normalized());
    const Eigen::Vector3d t(2.0 * f, 0.5 * f * f / 10, 1000);
    for (int m = 0; m < kMarkerCount; ++m) {
      const Eigen::Vector3d local(100 * std::sin(m * 1.7), 100 * std::cos(m * 2.3), 20.0 * m);
      d.at(f, m) = R * local + t;
    }
  }
  return d;
}
}  // namespace

TEST_CASE("gaps: a short gap on a smooth path is filled closely and not reported") {
  MarkerData d = rigid_body(100);
  const MarkerData truth = d;
  for (int f = 40; f < 50; ++f) d.seen[static_cast<size_t>(f) * kMarkerCount + LKNE] = 0;
  const auto rep = fill_gaps(d);
  CHECK(rep.empty());
  for (int f = 40; f < 50; ++f) CHECK((d.at(f, LKNE) - truth.at(f, LKNE)).norm() < 1.0);
}

TEST_CASE("gaps: a long gap is rebuilt from its rigid cluster and reported") {
  MarkerData d = rigid_body(300);
  const MarkerData truth = d;
  for (int f = 100; f < 200; ++f) d.seen[static_cast<size_t>(f) * kMarkerCount + LFHD] = 0;
  const auto rep = fill_gaps(d);
  REQUIRE(rep.size() == 1);
  CHECK(rep[0].marker == "LFHD");
  CHECK(rep[0].first == 100);
  CHECK(rep[0].last == 199);
  CHECK(rep[0].filled_by == "rigid cluster");
  for (int f = 100; f < 200; ++f) CHECK((d.at(f, LFHD) - truth.at(f, LFHD)).norm() < 1e-6);
}

TEST_CASE("gaps: a glitch far from the running median is rejected and refilled") {
  MarkerData d = rigid_body(100);
  const MarkerData truth = d;
  d.at(50, RANK) += Eigen::Vector3d(400, 0, 0);
  d.at(51, RANK) += Eigen::Vector3d(400, 0, 0);
  CHECK(reject_spikes(d) == 2);
  fill_gaps(d);
  CHECK((d.at(50, RANK) - truth.at(50, RANK)).norm() < 1.0);
}
