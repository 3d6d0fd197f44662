// Motion metrics: geodesic distance, foot sliding, beat alignment score, bone-length constancy.
#include <catch2/catch.hpp>

#include <cmath>

#include "motion/metrics.h"
#include "tests/motion/procedural.h"

using namespace choreo::motion;

TEST_CASE("metrics: geodesic distance per joint and frame") {
  Motion a = choreo::test::procedural_dance(10), b = a;
  for (int f = 0; f < 10; ++f) b.q(f, 3) = b.q(f, 3) * Eigen::Quaterniond(Eigen::AngleAxisd(0.25, Eigen::Vector3d::UnitX()));
  const GeodesicReport r = geodesic_distance(a, b);
  CHECK(r.per_joint_mean[3] == Approx(0.25));
  CHECK(r.per_joint_mean[2] == Approx(0).margin(1e-12));
  CHECK(r.per_frame_joint[5 * a.joints() + 3] == Approx(0.25));
  CHECK(r.mean == Approx(0.25 / a.joints()));
  b.resize(9);
  CHECK_THROWS(geodesic_distance(a, b));
}

TEST_CASE("metrics: foot sliding is zero for planted feet and the drift speed for sliding ones") {
  Motion m;
  m.skeleton = choreo::test::procedural_skeleton();
  m.fps = 80;
  m.resize(160);
  for (int f = 0; f < 160; ++f) m.root_pos[static_cast<size_t>(f)] = Eigen::Vector3d(0, 0, 950);
  FootSlideReport still = foot_sliding(m);
  CHECK(still.mean_mm_s == Approx(0).margin(1e-9));
  CHECK(still.contact_frames[0] == 159);
  for (int f = 0; f < 160; ++f) m.root_pos[static_cast<size_t>(f)] = Eigen::Vector3d(3.0 * f, 4.0 * f, 950);  // 5 mm/frame = 400 mm/s
  CHECK(foot_sliding(m).mean_mm_s == Approx(400));
  // Lifted feet are not in contact: lift the whole body half the time.
  for (int f = 0; f < 160; ++f) m.root_pos[static_cast<size_t>(f)].z() = (f / 20) % 2 ? 1200 : 950;
  const FootSlideReport half = foot_sliding(m);
  CHECK(half.contact_frames[0] < 100);
  CHECK(half.mean_mm_s == Approx(400));
}

TEST_CASE("metrics: beat alignment score (Li et al. 2021)") {
  const std::vector<double> music = {0.5, 1.0, 1.5, 2.0};
  CHECK(beat_alignment_score(music, music) == Approx(1));
  const std::vector<double> off = {0.55, 1.05};
  CHECK(beat_alignment_score(off, music) == Approx(std::exp(-0.05 * 0.05 / (2 * 0.05 * 0.05))));
  // Directions differ: two kinematic beats on two of four music beats.
  const std::vector<double> some = {0.5, 1.0};
  CHECK(beat_alignment_score(some, music) == Approx(1));
  CHECK(beat_alignment_score(some, music, 0.05, true) < 0.6);
  CHECK(beat_alignment_score({}, music) == 0);
}

TEST_CASE("metrics: bone-length constancy of FK output is exact, of noisy positions is not") {
  const Motion m = choreo::test::procedural_dance(50);
  auto p = forward_kinematics_all(m);
  const BoneLengthReport r = bone_length_constancy(m.skeleton, p, 50);
  CHECK(r.max_relative_std < 1e-12);
  CHECK(r.mean_mm[static_cast<size_t>(kLShank - 1)] == Approx(400));
  for (int f = 0; f < 50; f += 2) p[static_cast<size_t>(f) * m.joints() + kLShank].z() += 40;
  const BoneLengthReport n = bone_length_constancy(m.skeleton, p, 50);
  CHECK(n.max_relative_std > 0.04);
}
