// Motion-quality measures on motions with hand-computable answers: a body gliding at a constant
// speed with its feet on the floor skates at that speed; a root path p(t) = c t^3 has jerk 6c;
// headings differ by the turn about the vertical only.
#include <catch2/catch.hpp>

#include <cmath>

#include "motion/motion_quality.h"
#include "tests/motion/procedural.h"

using namespace choreo::motion;

namespace {
// The procedural skeleton standing still (every rotation identity), root path given per frame.
Motion standing(int frames, const std::function<Eigen::Vector3d(int)>& root) {
  Motion m;
  m.skeleton = choreo::test::procedural_skeleton();
  m.fps = 80;
  m.resize(frames);
  for (int f = 0; f < frames; ++f) m.root_pos[static_cast<size_t>(f)] = root(f);
  return m;
}
}  // namespace

TEST_CASE("motion quality: feet gliding on the floor skate at the glide speed") {
  const Motion still = standing(100, [](int) { return Eigen::Vector3d(0, 0, 950); });
  const auto floors = floor_levels(still);
  REQUIRE(floors.size() == 4);
  const Pooled s0 = foot_skating(still, 0, 99, floors);
  CHECK(s0.count == 4 * 99);  // four joints, 99 steps, all in contact
  CHECK(s0.mean() == Approx(0).margin(1e-9));

  // 3 mm + 4 mm per frame = 5 mm/frame = 400 mm/s, below the 500 mm/s contact limit.
  const Motion glide = standing(100, [](int f) { return Eigen::Vector3d(3.0 * f, 4.0 * f, 950); });
  const Pooled s1 = foot_skating(glide, 10, 30, floor_levels(glide));
  CHECK(s1.count == 4 * 20);  // the steps 10->11 ... 29->30
  CHECK(s1.mean() == Approx(400));

  // 8 mm/frame = 640 mm/s: a foot that fast is swinging, not planted.
  const Motion sweep = standing(100, [](int f) { return Eigen::Vector3d(8.0 * f, 0, 950); });
  CHECK(foot_skating(sweep, 0, 99, floor_levels(sweep)).count == 0);

  // Lifted 100 mm above the floor half the time: only the steps with both ends down count.
  const Motion hop = standing(160, [](int f) { return Eigen::Vector3d(3.0 * f, 4.0 * f, (f / 20) % 2 ? 1050 : 950); });
  const Pooled s2 = foot_skating(hop, 0, 159, floor_levels(hop));
  CHECK(s2.count == 4 * (4 * 19));  // four grounded stretches of 20 frames, 19 steps each
  CHECK(s2.mean() == Approx(400));
  CHECK_THROWS(foot_skating(hop, 0, 159, {0.0}));  // one floor per joint

  // Contacts from another motion (the truth): where it stood still, the sweep's 640 mm/s counts.
  const Pooled s3 = foot_skating(sweep, still, 0, 99, floors);
  CHECK(s3.count == 4 * 99);
  CHECK(s3.mean() == Approx(640));
  CHECK(foot_skating(still, sweep, 0, 99, floors).count == 0);  // the sweep never plants a foot
  CHECK_THROWS(foot_skating(sweep, hop, 0, 99, floors));       // frames differ
}

TEST_CASE("motion quality: jerk of a cubic path is 6c, of a straight line zero") {
  const double c = 2000.0;  // mm/s^3: x = c t^3 has jerk 6c = 12 m/s^3
  const Motion cubic = standing(40, [&](int f) {
    const double t = f / 80.0;
    return Eigen::Vector3d(c * t * t * t, 0, 950);
  });
  const Pooled j = jerk(cubic, 5, 20);
  CHECK(j.count == cubic.joints() * 13);  // stencils [5,8] ... [17,20]
  CHECK(j.mean() == Approx(6 * c / 1000).epsilon(1e-6));
  const Motion line = standing(40, [](int f) { return Eigen::Vector3d(7.0 * f, -2.0 * f, 950); });
  CHECK(jerk(line, 0, 39).mean() == Approx(0).margin(1e-6));
  CHECK(jerk(line, 0, 2).count == 0);  // no whole stencil
}

TEST_CASE("motion quality: heading error counts the turn about the vertical, wrapped") {
  using Eigen::AngleAxisd;
  using Eigen::Quaterniond;
  using Eigen::Vector3d;
  const Quaterniond a(AngleAxisd(30 * M_PI / 180, Vector3d::UnitZ()));
  CHECK(heading_error_deg(a, Quaterniond::Identity()) == Approx(30));
  const Quaterniond b(AngleAxisd(350 * M_PI / 180, Vector3d::UnitZ())), c(AngleAxisd(10 * M_PI / 180, Vector3d::UnitZ()));
  CHECK(heading_error_deg(b, c) == Approx(20));
  CHECK(heading_error_deg(c, b) == Approx(20));
  const Quaterniond tilt(AngleAxisd(0.4, Vector3d::UnitX()));  // a roll keeps the heading
  CHECK(heading_error_deg(a * tilt, a) == Approx(0).margin(1e-9));
}
