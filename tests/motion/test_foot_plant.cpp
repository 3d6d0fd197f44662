// Foot planting: two-bone IK reaches what it can reach and leaves the rest of the body alone; a
// body that drifts over a planted stance keeps its feet where the context put them.
#include <catch2/catch.hpp>

#include <cmath>

#include "motion/foot_plant.h"
#include "tests/motion/procedural.h"

using namespace choreo::motion;
using Eigen::AngleAxisd;
using Eigen::Quaterniond;
using Eigen::Vector3d;

namespace {

// A crouched stance (hips flexed, knees bent, feet level) whose root slides `drift` mm along +x
// over frames [20, 40) and stands still otherwise.
Motion drifting_stance(double drift, int frames = 60) {
  Motion m;
  m.skeleton = choreo::test::procedural_skeleton();
  m.resize(frames);
  for (int f = 0; f < frames; ++f) {
    const double x = drift * std::clamp((f - 20) / 20.0, 0.0, 1.0);
    m.root_pos[static_cast<size_t>(f)] = Vector3d(x, 0, 800);
    for (int side : {kLThigh, kRThigh}) {
      m.q(f, side) = Quaterniond(AngleAxisd(-0.4, Vector3d::UnitY()));
      m.q(f, side + 1) = Quaterniond(AngleAxisd(0.8, Vector3d::UnitY()));
      m.q(f, side + 2) = Quaterniond(AngleAxisd(-0.4, Vector3d::UnitY()));
    }
  }
  return m;
}

double horizontal(const Vector3d& a, const Vector3d& b) { return std::hypot(a.x() - b.x(), a.y() - b.y()); }

}  // namespace

TEST_CASE("two_bone_ik: the ankle reaches a reachable target, the foot takes the asked rotation, the rest stays") {
  Motion m = choreo::test::procedural_dance(40);
  const int f = 17;
  const auto before = forward_kinematics(m, f);
  const Quaterniond foot_rot(AngleAxisd(0.3, Vector3d(1, 2, 3).normalized()));
  for (const Vector3d& shift : {Vector3d(30, -20, 10), Vector3d(-60, 40, 80), Vector3d(0, 0, 40)}) {
    Motion x = m;
    const Vector3d target = before[kLFoot] + shift;
    INFO("shift " << shift.transpose() << ", hip-ankle " << (before[kLFoot] - before[kLThigh]).norm());
    two_bone_ik(x, f, kLThigh, kLShank, kLFoot, target, foot_rot);
    const auto after = forward_kinematics(x, f);
    CHECK((after[kLFoot] - target).norm() < 1e-6);
    CHECK(global_rotations(x, f)[kLFoot].angularDistance(foot_rot) < 1e-9);
    CHECK((after[kLThigh] - before[kLThigh]).norm() < 1e-9);  // the hip does not move
    for (int j : {static_cast<int>(kHead), static_cast<int>(kRFoot), static_cast<int>(kRToe), static_cast<int>(kLHand)})
      CHECK((after[static_cast<size_t>(j)] - before[static_cast<size_t>(j)]).norm() < 1e-9);
    CHECK(x.root_pos[f] == m.root_pos[f]);
  }
  // Out of reach: the leg points at the target, just short of straight.
  Motion x = m;
  const Vector3d far = before[kLThigh] + Vector3d(0, 0, -2000);
  two_bone_ik(x, f, kLThigh, kLShank, kLFoot, far, foot_rot);
  const auto after = forward_kinematics(x, f);
  const Vector3d reach = after[kLFoot] - after[kLThigh];
  CHECK(reach.normalized().dot(Vector3d(0, 0, -1)) > 1 - 1e-9);
  CHECK(reach.norm() == Approx(790).epsilon(1e-3));
  CHECK(reach.norm() < 790);
  CHECK_THROWS_AS(two_bone_ik(x, f, kLThigh, kLFoot, kLToe, far, foot_rot), std::invalid_argument);
}

TEST_CASE("plant_feet: a stance the root drifts over keeps its feet where the context put them") {
  Motion m = drifting_stance(20);
  const std::vector<double> floors = {forward_kinematics(m, 0)[kLFoot].z(), forward_kinematics(m, 0)[kRFoot].z()};
  const int first = 10, last = 50;
  // Unplanted, the feet ride with the root: 20 mm.
  CHECK(horizontal(forward_kinematics(m, 45)[kLFoot], forward_kinematics(m, 5)[kLFoot]) == Approx(20));
  Motion p = m;
  CHECK(plant_feet(p, first, last, floors) == 2);  // one held run per foot, over the whole stretch
  for (int f = 0; f < m.frames(); ++f) {
    const auto a = forward_kinematics(p, f), b = forward_kinematics(m, f);
    CHECK(p.root_pos[static_cast<size_t>(f)] == m.root_pos[static_cast<size_t>(f)]);
    if (f < first || f > last) {
      for (int j = 0; j < m.joints(); ++j) CHECK((a[static_cast<size_t>(j)] - b[static_cast<size_t>(j)]).norm() < 1e-9);
      continue;
    }
    for (int foot : {static_cast<int>(kLFoot), static_cast<int>(kRFoot), static_cast<int>(kLToe), static_cast<int>(kRToe)}) {
      // Held at frame first − 1's place (the context), heights kept, the toes with them.
      CHECK(horizontal(a[static_cast<size_t>(foot)], forward_kinematics(m, first - 1)[static_cast<size_t>(foot)]) < 1e-6);
      CHECK(a[static_cast<size_t>(foot)].z() == Approx(b[static_cast<size_t>(foot)].z()).margin(1e-6));
    }
    CHECK((a[kHead] - b[kHead]).norm() < 1e-9);
  }

  // The two edges disagree by more than the contact height: the foot travelled, nothing is held.
  Motion q = drifting_stance(200);
  CHECK(plant_feet(q, first, last, floors) == 0);
  CHECK(forward_kinematics(q, 30)[kLFoot] == forward_kinematics(drifting_stance(200), 30)[kLFoot]);
  // Feet above their contact height are not planted; a range without context is refused.
  Motion high = m;
  CHECK(plant_feet(high, first, last, {floors[0] - 100, floors[1] - 100}) == 0);
  CHECK(high.rot == m.rot);
  CHECK_THROWS_AS(plant_feet(high, 0, 10, floors), std::invalid_argument);
  CHECK_THROWS_AS(plant_feet(high, 10, 59, floors), std::invalid_argument);
  CHECK_THROWS_AS(plant_feet(high, 10, 20, {0.0}), std::invalid_argument);
}

TEST_CASE("plant_feet: a run inside the stretch is held at its middle and fades in and out") {
  // The root drifts all the way (so no run reaches both edges), slowly enough to count as planted.
  Motion m = drifting_stance(0, 80);
  for (int f = 0; f < m.frames(); ++f) m.root_pos[static_cast<size_t>(f)].x() = 2.0 * f;  // 160 mm/s
  // Lift the feet (knees bent further) outside frames [30, 50].
  for (int f = 0; f < m.frames(); ++f)
    if (f < 30 || f > 50)
      for (int side : {kLThigh, kRThigh}) {
        m.q(f, side) = Quaterniond(AngleAxisd(-0.9, Vector3d::UnitY()));
        m.q(f, side + 1) = Quaterniond(AngleAxisd(1.6, Vector3d::UnitY()));
      }
  const std::vector<double> floors = {forward_kinematics(m, 40)[kLFoot].z(), forward_kinematics(m, 40)[kRFoot].z()};
  Motion p = m;
  FootPlantOptions opt;
  opt.ramp = 5;
  CHECK(plant_feet(p, 10, 70, floors, opt) == 2);
  const Vector3d anchor = forward_kinematics(m, 40)[kLFoot];
  // The lift's first and last frames move fast by central difference: the run is [31, 49].
  for (int f = 31; f <= 49; ++f) CHECK(horizontal(forward_kinematics(p, f)[kLFoot], anchor) < 1e-6);
  // Outside the run and its ramps the leg is as given; within a ramp it lies between.
  CHECK(p.q(20, kLThigh).angularDistance(m.q(20, kLThigh)) < 1e-12);
  const double own = horizontal(forward_kinematics(m, 27)[kLFoot], anchor);
  const double ramped = horizontal(forward_kinematics(p, 27)[kLFoot], anchor);
  CHECK(ramped < own);
  CHECK(ramped > 0);
}
