// Stage-2 tools on procedural motion: kinematic beats, beat anchors, time warp, root alignment,
// linear blending, and stitching through a pack written from a synthetic library.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>

#include "motion/blend.h"
#include "motion/kinematic_beats.h"
#include "motion/motion_pack.h"
#include "motion/quat.h"
#include "motion/root_align.h"
#include "motion/stitch.h"
#include "motion/time_warp.h"
#include "tests/motion/procedural.h"
#include "tests/motion/synthetic_library.h"
#include "tests/support/shared_data.h"

using namespace choreo::motion;
using choreo::test::synthetic_library;

namespace {
// Limbs swing with period `period` frames: limb speed is zero at the turning points, i.e. at
// frames period/4 + k period/2.
Motion pendulum(int frames, double period) {
  Motion m;
  m.skeleton = choreo::test::procedural_skeleton();
  m.fps = 80;
  m.resize(frames);
  for (int f = 0; f < frames; ++f) {
    m.root_pos[static_cast<size_t>(f)] = Eigen::Vector3d(0, 0, 950);
    const double a = 0.6 * std::sin(2 * M_PI * f / period);
    for (int j : {kLUpperArm, kRUpperArm, kLThigh, kRThigh})
      m.q(f, j) = Eigen::Quaterniond(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()));
  }
  return m;
}

}  // namespace

TEST_CASE("stage2: kinematic beats are the turning points of a swing") {
  const Motion m = pendulum(400, 80);
  const auto kb = kinematic_beats(m);
  REQUIRE(kb.size() >= 8);
  for (double b : kb) {
    const double phase = std::fmod(b - 20, 40);  // turning points at 20, 60, 100, ...
    CHECK(std::min(phase, 40 - phase) < 1.5);
  }
  const auto a = beat_anchors(kb, 400, 10);
  REQUIRE(a.size() == 11);
  CHECK(a.front() == 0);
  CHECK(a.back() == 399);
  for (size_t k = 1; k < a.size(); ++k) CHECK(a[k] > a[k - 1]);
}

TEST_CASE("stage2: time warp puts each anchor's pose on its target time") {
  const Motion clip = choreo::test::procedural_dance(200);
  const std::vector<double> anchors = {0, 37.5, 120, 199}, targets = {1.0, 1.2, 2.0, 2.5};
  const Motion w = time_warp(clip, anchors, targets, 80, 0, 240);
  REQUIRE(w.frames() == 240);
  for (size_t k = 0; k < anchors.size(); ++k) {
    const int f = static_cast<int>(std::lround(targets[k] * 80));
    Motion expect = clip;
    sample_pose(clip, anchors[k], expect, 0);
    for (int j = 0; j < clip.joints(); ++j) CHECK(geodesic(w.q(f, j), expect.q(0, j)) < 1e-9);
  }
  for (int j = 0; j < clip.joints(); ++j) CHECK(geodesic(w.q(10, j), clip.q(0, j)) < 1e-12);  // held before the first beat
  CHECK_THROWS(time_warp(clip, {0, 10}, {1.0, 0.5}, 80, 0, 10));
}

TEST_CASE("stage2: root alignment matches ground position and heading, keeps height") {
  Motion a = choreo::test::procedural_dance(100), b = choreo::test::procedural_dance(100);
  for (int f = 0; f < 100; ++f) b.root_pos[static_cast<size_t>(f)] += Eigen::Vector3d(5000, -3000, 7);
  const double h0 = b.root_pos[0].z();
  align_root_to(b, a, 99);
  CHECK(b.root_pos[0].x() == Approx(a.root_pos[99].x()));
  CHECK(b.root_pos[0].y() == Approx(a.root_pos[99].y()));
  CHECK(b.root_pos[0].z() == Approx(h0));
  CHECK(heading(b.q(0, 0)) == Approx(heading(a.q(99, 0))));
  // The path is turned rigidly: distances along it are unchanged.
  const Motion c = choreo::test::procedural_dance(100);
  CHECK((b.root_pos[50] - b.root_pos[0]).norm() == Approx((c.root_pos[50] - c.root_pos[0]).norm()));
}

TEST_CASE("stage2: linear blending interpolates between the bounding poses") {
  Motion m = choreo::test::procedural_dance(100);
  const Motion orig = m;
  blend_linear(m, 30, 20);
  for (int i = 0; i < 20; ++i) {
    const double t = (i + 1) / 21.0;
    for (int j = 0; j < m.joints(); ++j) CHECK(geodesic(m.q(30 + i, j), slerp(orig.q(29, j), orig.q(50, j), t)) < 1e-9);
    CHECK((m.root_pos[static_cast<size_t>(30 + i)] - ((1 - t) * orig.root_pos[29] + t * orig.root_pos[50])).norm() < 1e-9);
  }
  CHECK(geodesic(m.q(29, 3), orig.q(29, 3)) < 1e-12);
  CHECK(geodesic(m.q(50, 3), orig.q(50, 3)) < 1e-12);
  CHECK_THROWS(blend_linear(m, 0, 5));
}

TEST_CASE("stage2: a pack round-trips clips and a stitched dance lands clips on the beats") {
  const std::string dir = choreo::test::make_temp_dir("pack");
  const CauLibrary lib = synthetic_library();
  const PackStats st = write_motion_pack(lib, dir, "test");
  CHECK(st.clips == 3);
  const MotionPack pack = MotionPack::load(dir);
  REQUIRE(pack.caus() == std::vector<std::string>{"C-1-1", "C-2-1", "R-1-1"});
  CHECK(pack.info("C-2-1").beats == 4);
  CHECK(pack.no_motion().size() == 1);
  const Motion c = pack.clip("C-2-1");
  REQUIRE(c.frames() == lib.clips[1].motion.frames());
  for (int f = 0; f < c.frames(); ++f) {
    for (int j = 0; j < c.joints(); ++j) CHECK(geodesic(c.q(f, j), lib.clips[1].motion.q(f, j)) < 2e-4);
    CHECK((c.root_pos[static_cast<size_t>(f)] - lib.clips[1].motion.root_pos[static_cast<size_t>(f)]).norm() < 1e-3);
  }
  CHECK_THROWS_WITH(pack.info("X-9-9"), Catch::Contains("X-9-9"));

  std::vector<double> beats;
  for (int k = 0; k <= 12; ++k) beats.push_back(0.5 + 0.45 * k);
  StitchOptions so;
  so.gap = 16;
  const StitchedDance d = stitch_dance(pack, {"C-1-1", "R-1-1", "C-2-1"}, beats, so);
  REQUIRE(d.clips.size() == 3);
  REQUIRE(d.transitions.size() == 2);
  CHECK(d.clips[1].first_frame == std::lround(beats[4] * 80));
  CHECK(d.motion.frames() == std::lround(beats[12] * 80) + 1);
  CHECK(d.transitions[0].gap_len == 16);
  CHECK(d.transitions[0].gap_start == d.clips[1].first_frame - 8);
  CHECK(d.transitions[0].window_len == 16 + 2 * 64);
  // Outside the gaps, the pose at a beat is the clip's pose at its anchor.
  const Motion c1 = pack.clip_on_default_skeleton("R-1-1");
  const int f = static_cast<int>(std::lround(beats[6] * 80));  // R-1-1's 3rd beat (anchor 2)
  Motion expect = c1;
  sample_pose(c1, pack.info("R-1-1").beat_anchors[2], expect, 0);
  for (int j = 1; j < c1.joints(); ++j) CHECK(geodesic(d.motion.q(f, j), expect.q(0, j)) < 1e-3);
  // Roots continue: no jump at the boundaries bigger than a normal step.
  for (int g = 1; g < d.motion.frames(); ++g) CHECK((d.motion.root_pos[static_cast<size_t>(g)] - d.motion.root_pos[static_cast<size_t>(g - 1)]).norm() < 20);
  CHECK_THROWS_WITH(stitch_dance(pack, {"C-1-1", "R-1-1"}, {0, 1, 2}, so), Catch::Contains("needs 9 beat times"));
  CHECK_THROWS_WITH(stitch_dance(pack, {"nope"}, beats, so), Catch::Contains("nope"));
}

TEST_CASE("stage2: a CAU without motion holds the previous pose when asked, else fails") {
  const std::string dir = choreo::test::make_temp_dir("packhold");
  write_motion_pack(synthetic_library(), dir, "test");
  const MotionPack pack = MotionPack::load(dir);
  std::vector<double> beats;
  for (int k = 0; k <= 10; ++k) beats.push_back(0.5 * k);
  StitchOptions so;
  so.gap = 0;
  CHECK_THROWS_WITH(stitch_dance(pack, {"C-1-1", "W-1-1", "C-2-1"}, beats, so), Catch::Contains("W-1-1"));
  so.hold_missing = true;
  const StitchedDance d = stitch_dance(pack, {"C-1-1", "W-1-1", "C-2-1"}, beats, so);
  REQUIRE(d.clips.size() == 3);
  CHECK(d.clips[1].held);
  CHECK(d.clips[2].first_frame == 6 * 40);  // C-1-1 4 beats + W-1-1 2 beats at 0.5 s
  const int a = d.clips[1].first_frame, b = d.clips[2].first_frame - 1;
  for (int j = 0; j < d.motion.joints(); ++j) CHECK(geodesic(d.motion.q(a, j), d.motion.q(b, j)) < 1e-12);
  CHECK((d.motion.root_pos[static_cast<size_t>(a)] - d.motion.root_pos[static_cast<size_t>(a - 1)]).norm() < 1e-9);
}

TEST_CASE("stage2: a truncated pack is rejected with the file named") {
  const std::string dir = choreo::test::make_temp_dir("packbad");
  write_motion_pack(synthetic_library(), dir, "test");
  std::filesystem::resize_file(dir + "/clips_C.bin", 100);
  CHECK_THROWS_WITH(MotionPack::load(dir), Catch::Contains(dir + "/clips_C.bin") && Catch::Contains("truncated"));
  CHECK_THROWS_WITH(MotionPack::load(dir + "/nowhere"), Catch::Contains("nowhere"));
}
