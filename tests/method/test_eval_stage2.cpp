// Stage-2 evaluation pieces on procedural motion: the gap layout at every window, heading- and
// position-invariant FID segments, a feature extractor that trains deterministically and loads
// back, the nets run at other windows, and nets whose output is zero reproducing linear blending
// through the whole inpainting path.
#include <catch2/catch.hpp>

#include <filesystem>

#include "apps/method/eval_stage2.h"
#include "core/autograd.h"
#include "motion/blend.h"
#include "motion/quat.h"
#include "tests/motion/procedural.h"
#include "tests/support/shared_data.h"

using namespace choreo;
using namespace choreo::method;

namespace {

MotionFeatures tiny_features(const std::vector<motion::Motion>& train, int steps = 20) {
  FeatureTrainOptions o;
  o.steps = steps;
  o.batch = 16;
  o.seed = 7;
  return train_motion_features(train, {"a", "b"}, o);
}

// A pair of nets for the procedural skeleton whose every parameter is zero: their output is zero.
InpaintModels zero_nets(int joints) {
  Generator gen(1);
  InpaintModels m;
  for (const char* part : {"joint", "root"}) {
    nn::InpaintNetOptions o = nn::InpaintNetOptions::preset(part, "flat32");
    o.params = std::string(part) == "joint" ? 4 * (joints - 1) : 7;
    auto net = std::make_unique<nn::InpaintNet>(o, gen);
    for (auto& [name, t] : net->named_parameters()) std::fill_n(t.data(), t.numel(), real(0));
    (std::string(part) == "joint" ? m.joint : m.root) = std::move(net);
  }
  return m;
}

}  // namespace

TEST_CASE("eval-inpaint layout: W + 128 frame windows every 96 frames, the gap in the middle, segments over it", "[method]") {
  for (int W : {16, 32, 64, 128}) {
    GapLayout g;
    g.gap = W;
    REQUIRE_NOTHROW(check_layout(g));
    CHECK(g.window() == W + 128);
    CHECK(g.gap_start() == 64);
    const std::vector<int> starts = gap_window_starts(1000, g);
    REQUIRE(!starts.empty());
    for (size_t i = 0; i < starts.size(); ++i) CHECK(starts[i] == static_cast<int>(96 * i));
    CHECK(starts.back() + g.window() <= 1000);
    CHECK(starts.back() + 96 + g.window() > 1000);  // no window left out
    const std::vector<int> seg = gap_segment_starts(g.gap_start(), W);
    CHECK(static_cast<int>(seg.size()) == W / 4);
    CHECK(seg.front() + kSegmentFrames / 2 == g.gap_start());  // the first is centred on the gap's first frame
    CHECK(seg.back() + kSegmentFrames / 2 == g.gap_start() + W - 4);
    CHECK(seg.front() >= 0);
    CHECK(seg.back() + kSegmentFrames <= g.window());
  }
  GapLayout odd;
  odd.gap = 20;  // 148 frames: not divisible by 16
  CHECK_THROWS(check_layout(odd));
  CHECK(gap_window_starts(100, GapLayout{}).empty());  // shorter than one window
}

TEST_CASE("eval-inpaint features: invariant to where the dancer stands and faces, deterministic training, loaded back", "[method]") {
  const std::vector<motion::Motion> train = {test::procedural_dance(300), test::procedural_dance(200, 80)};
  const MotionFeatures a = tiny_features(train);
  const MotionFeatures b = tiny_features(train);
  std::vector<float> seg;
  segment_features(a, train[0], 40, &seg);
  REQUIRE(seg.size() == static_cast<size_t>(kSegmentFrames * 3 * train[0].joints()));
  CHECK(a.encode(seg) == b.encode(seg));  // same seed, same extractor

  // The same motion turned by 1 rad about the vertical and moved 2 m: the same features.
  motion::Motion moved = train[0];
  const Eigen::AngleAxisd turn(1.0, Eigen::Vector3d::UnitZ());
  for (int f = 0; f < moved.frames(); ++f) {
    moved.root_pos[static_cast<size_t>(f)] = turn * moved.root_pos[static_cast<size_t>(f)] + Eigen::Vector3d(2000, -500, 0);
    moved.q(f, 0) = Eigen::Quaterniond(turn) * moved.q(f, 0);
  }
  std::vector<float> seg2;
  segment_features(a, moved, 40, &seg2);
  for (size_t i = 0; i < seg.size(); ++i) REQUIRE(seg2[i] == Approx(seg[i]).margin(1e-5));
  // A different body size does not count either: features use the extractor's skeleton.
  motion::Motion tall = train[0];
  for (auto& o : tall.skeleton.offsets) o *= 1.3;
  std::vector<float> seg3;
  segment_features(a, tall, 40, &seg3);
  CHECK(seg3 == seg);

  const std::string dir = test::make_temp_dir("eval-stage2-features");
  save_motion_features(a, dir + "/f.safetensors");
  const MotionFeatures c = load_motion_features(dir + "/f.safetensors");
  CHECK(c.encode(seg) == a.encode(seg));
  CHECK(c.trained_on == std::vector<std::string>{"a", "b"});
  CHECK(c.steps == 20);
  CHECK_THROWS_WITH(load_motion_features(dir + "/none.safetensors"), Catch::Contains("none.safetensors: no such file"));
  // A real motion scores a low FID against itself (the matrix square root leaves a few 1e-9 of
  // rounding, more in a Debug build; FIDs here are of order 1-20).
  const GaussianStats ref = reference_stats(a, {train[0]});
  CHECK(frechet_distance(ref, ref) == Approx(0).margin(1e-6));
}

TEST_CASE("eval-inpaint nets: copies at another window give the same output at 192, run at every window", "[method]") {
  const motion::Motion m = test::procedural_dance(400);
  Generator gen(5);
  InpaintModels nets;
  nn::InpaintNetOptions oj = nn::InpaintNetOptions::preset("joint", "flat32"), orr = nn::InpaintNetOptions::preset("root", "flat32");
  oj.params = 4 * (m.joints() - 1);
  nets.joint = std::make_unique<nn::InpaintNet>(oj, gen);
  nets.root = std::make_unique<nn::InpaintNet>(orr, gen);
  InpaintModels same = nets_at_window(nets, 192);
  NoGradGuard ng;
  nets.root->eval(), same.root->eval();
  Tensor x = Tensor::empty({1, 192, 7});
  for (index_t i = 0; i < x.numel(); ++i) x.data()[i] = static_cast<real>(std::sin(0.1 * static_cast<double>(i)));
  const Tensor y0 = nets.root->forward(x), y1 = same.root->forward(x);
  for (index_t i = 0; i < y0.numel(); ++i) REQUIRE(y0.data()[i] == y1.data()[i]);
  for (int W : {16, 32, 128}) {
    GapLayout g;
    g.gap = W;
    InpaintModels at = nets_at_window(nets, g.window());
    motion::Motion w = m.slice(10, g.window());
    motion::blend_linear(w, g.gap_start(), W);
    const motion::Motion before = w;
    inpaint_gaps(at, g, {{&w, 0}});
    double moved = 0;  // random nets change the gap, and nothing outside it
    for (int f = 0; f < w.frames(); ++f) {
      const double d = (w.root_pos[static_cast<size_t>(f)] - before.root_pos[static_cast<size_t>(f)]).norm();
      if (f < g.gap_start() || f >= g.gap_start() + W) REQUIRE(d == 0);
      else moved += d;
    }
    CHECK(moved > 0);
  }
}

TEST_CASE("eval-inpaint: nets that output zero score exactly as linear blending, at every window", "[method]") {
  const std::vector<motion::Motion> held = {test::procedural_dance(700)};
  const MotionFeatures feat = tiny_features({test::procedural_dance(300), test::procedural_dance(250)});
  const GaussianStats ref = reference_stats(feat, held);
  InpaintModels zero = zero_nets(held[0].joints());
  for (int W : {16, 32, 64, 128}) {
    GapLayout g;
    g.gap = W;
    const GapEvaluation ev = evaluate_gaps(held, g, &zero, feat, ref, motion::ContactOptions{});
    CHECK(ev.windows == static_cast<int>(gap_window_starts(700, g).size()));
    REQUIRE(ev.has_nets);
    CHECK(ev.linear.joint_deg.mean() > 0.1);  // a procedural dance does not move linearly
    CHECK(ev.linear.root_mm.mean() > 0);
    CHECK(ev.inpaint.joint_deg.mean() == Approx(ev.linear.joint_deg.mean()).epsilon(1e-3));
    CHECK(ev.inpaint.root_mm.mean() == Approx(ev.linear.root_mm.mean()).epsilon(1e-3).margin(0.05));
    CHECK(ev.inpaint.heading_deg.mean() == Approx(ev.linear.heading_deg.mean()).epsilon(1e-3).margin(1e-3));
    CHECK(ev.inpaint.jerk_m_s3.mean() == Approx(ev.linear.jerk_m_s3.mean()).epsilon(1e-2));
    CHECK(ev.inpaint.skate_on_truth_mm_s.count == ev.linear.skate_on_truth_mm_s.count);  // the truth's contacts
    CHECK(ev.inpaint.skate_on_truth_mm_s.mean() == Approx(ev.linear.skate_on_truth_mm_s.mean()).epsilon(1e-2).margin(0.1));
    CHECK(ev.inpaint.fid == Approx(ev.linear.fid).epsilon(1e-2).margin(1e-3));
    CHECK(ev.truth.segments.size() == ev.linear.segments.size());
    CHECK(ev.linear.fid >= 0);
  }
  // Without nets only linear blending is scored.
  const GapEvaluation lin = evaluate_gaps(held, GapLayout{}, nullptr, feat, ref, motion::ContactOptions{}, 2);
  CHECK(!lin.has_nets);
  CHECK(lin.windows == 2);
  CHECK(lin.inpaint.joint_deg.count == 0);
}
