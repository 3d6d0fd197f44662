// BVH export/import: round trips of procedural motion in several rotation orders, a hand-written
// file with known values, and malformed files.
#include <catch2/catch.hpp>

#include <random>

#include "motion/bvh.h"
#include "motion/quat.h"
#include "motion/skeleton.h"
#include "tests/motion/procedural.h"

using namespace choreo::motion;

TEST_CASE("bvh: round trip of procedural motion keeps rotations, root and offsets") {
  const Motion m = choreo::test::procedural_dance(120);
  for (const char* order : {"ZXY", "XYZ", "YZX"}) {
    BvhOptions o;
    o.order = order;
    const std::string text = format_bvh(m, o);
    const Motion r = parse_bvh(text, "rt.bvh", o);
    REQUIRE(r.frames() == m.frames());
    REQUIRE(r.joints() == m.joints());
    CHECK(r.fps == Approx(80));
    for (int j = 0; j < m.joints(); ++j) {
      CHECK(r.skeleton.names[static_cast<size_t>(j)] == m.skeleton.names[static_cast<size_t>(j)]);
      CHECK((r.skeleton.offsets[static_cast<size_t>(j)] - m.skeleton.offsets[static_cast<size_t>(j)]).norm() < 1e-4);
    }
    double worst = 0, worst_p = 0;
    for (int f = 0; f < m.frames(); ++f) {
      for (int j = 0; j < m.joints(); ++j) worst = std::max(worst, geodesic(r.q(f, j), m.q(f, j)));
      worst_p = std::max(worst_p, (r.root_pos[static_cast<size_t>(f)] - m.root_pos[static_cast<size_t>(f)]).norm());
    }
    CHECK(worst < 1e-6);     // 6 decimals of a degree
    CHECK(worst_p < 1e-4);   // mm
  }
}

TEST_CASE("bvh: the file is Y-up centimetres with the declared channel order") {
  Motion m = choreo::test::procedural_dance(2);
  m.root_pos[0] = Eigen::Vector3d(100, 200, 900);  // Z-up mm
  m.q(0, 0) = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));  // turn about vertical
  const std::string t = format_bvh(m);
  CHECK(t.find("CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation") != std::string::npos);
  CHECK(t.find("Frame Time: 0.01250000") != std::string::npos);
  const size_t at = t.find("Frame Time:");
  const std::string row = t.substr(t.find('\n', at) + 1, 60);
  // (x, y, z) mm Z-up -> (x, z, -y) cm Y-up; a turn about Z becomes a turn about Y (the 3rd angle).
  CHECK(row.rfind("10.000000 90.000000 -20.000000 0.000000 0.000000 90.000000", 0) == 0);
}

TEST_CASE("bvh: a hand-written file reads with the expected rotation") {
  const std::string text =
      "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Yrotation Xrotation Zrotation\n"
      " JOINT Knee\n {\n  OFFSET 0 -40 0\n  CHANNELS 3 Xrotation Yrotation Zrotation\n  End Site\n  {\n   OFFSET 0 -40 0\n  }\n }\n}\n"
      "MOTION\nFrames: 1\nFrame Time: 0.04\n1 2 3 0 0 0 90 0 0\n";
  BvhOptions raw;
  raw.y_up = false;
  raw.units_per_mm = 1;
  const Motion m = parse_bvh(text, "hand.bvh", raw);
  REQUIRE(m.joints() == 2);
  CHECK(m.fps == Approx(25));
  CHECK(m.root_pos[0].isApprox(Eigen::Vector3d(1, 2, 3)));
  const auto p = forward_kinematics(m, 0);
  CHECK((p[1] - Eigen::Vector3d(1, -38, 3)).norm() < 1e-9);
  CHECK(geodesic(m.q(0, 1), Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()))) < 1e-9);
}

TEST_CASE("bvh: malformed files fail with the file name and line") {
  const std::string good = format_bvh(choreo::test::procedural_dance(3));
  CHECK_NOTHROW(parse_bvh(good, "g.bvh"));
  CHECK_THROWS_WITH(parse_bvh("", "e.bvh"), Catch::Contains("e.bvh") && Catch::Contains("empty"));
  CHECK_THROWS_WITH(parse_bvh("hello", "x.bvh"), Catch::Contains("not a BVH"));
  for (size_t n = 10; n < good.size(); n += good.size() / 97) {
    INFO("truncated at " << n);
    CHECK_THROWS_WITH(parse_bvh(good.substr(0, n), "t.bvh"), Catch::StartsWith("t.bvh: line"));
  }
  std::string nan = good;
  nan.replace(nan.rfind(' ') + 1, std::string::npos, "nan\n");
  CHECK_THROWS_WITH(parse_bvh(nan, "n.bvh"), Catch::Contains("non-finite") || Catch::Contains("number"));
  std::string pos = good;
  pos.replace(pos.find("CHANNELS 3"), 10, "CHANNELS 4 Xposition");
  CHECK_THROWS_WITH(parse_bvh(pos, "p.bvh"), Catch::Contains("position channels"));
  CHECK_THROWS_WITH(parse_bvh(good + " 1 2 3", "x.bvh"), Catch::Contains("after the last frame"));
}
