// Stage 2's tensors on a procedural dance: a window written back into its own gap restores the
// motion (rotations and the root path), and windows past the motion's ends repeat its end frames.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>

#include "apps/method/stage2.h"
#include "apps/method/stage2_weights.h"
#include "motion/quat.h"
#include "tests/motion/procedural.h"

using namespace choreo;
using namespace choreo::method;

TEST_CASE("motion_window then write_gap restores a damaged gap", "[method]") {
  const motion::Motion m = test::procedural_dance(400);
  const int J = m.joints(), Pj = 4 * (J - 1);
  const int start = 100, gs = start + kGapStart;
  std::vector<float> joint(static_cast<size_t>(kWindow * Pj)), root(kWindow * 7);
  motion_window(m, start, joint.data(), root.data());

  motion::Motion damaged = m;
  for (int f = gs; f < gs + kGap; ++f) {
    damaged.root_pos[static_cast<size_t>(f)] += Eigen::Vector3d(500, -300, 80);
    for (int j = 0; j < J; ++j) damaged.q(f, j) = Eigen::Quaterniond::Identity();
  }
  write_gap(damaged, start, gs, kGap, joint.data(), root.data());
  double worst_deg = 0, worst_mm = 0;
  for (int f = 0; f < m.frames(); ++f) {
    for (int j = 0; j < J; ++j) worst_deg = std::max(worst_deg, motion::geodesic(m.q(f, j), damaged.q(f, j)) * 180 / M_PI);
    worst_mm = std::max(worst_mm, (m.root_pos[static_cast<size_t>(f)] - damaged.root_pos[static_cast<size_t>(f)]).norm());
  }
  CHECK(worst_deg < 1e-3);  // float storage of unit quaternions
  CHECK(worst_mm < 1e-2);   // float storage of cm-per-frame displacements

  // Only the gap is written: a window with a zeroed gap changes nothing outside it.
  motion::Motion other = m;
  std::fill(joint.begin(), joint.end(), 0.0f);
  std::fill(root.begin(), root.end(), 0.0f);
  write_gap(other, start, gs, kGap, joint.data(), root.data());
  for (int f : {0, gs - 1, gs + kGap, m.frames() - 1})
    for (int j = 0; j < J; ++j) CHECK((m.q(f, j).coeffs() - other.q(f, j).coeffs()).norm() == 0);
  CHECK_THROWS(write_gap(other, -kGapStart, 0, kGap, joint.data(), root.data()));  // no frame before the gap
}

TEST_CASE("motion_window repeats the end frames past the motion's edges", "[method]") {
  const motion::Motion m = test::procedural_dance(150);
  const int Pj = 4 * (m.joints() - 1);
  std::vector<float> joint(static_cast<size_t>(kWindow * Pj)), root(kWindow * 7);
  motion_window(m, -20, joint.data(), root.data());
  for (int t = 1; t <= 20; ++t)  // frames -19 .. 0 are all frame 0
    for (int p = 0; p < Pj; ++p) REQUIRE(joint[static_cast<size_t>(t * Pj + p)] == joint[static_cast<size_t>(p)]);
  for (int t = 0; t <= 20; ++t)  // and frame 0 has no displacement from its (clamped) predecessor
    for (int k = 0; k < 3; ++k) REQUIRE(root[static_cast<size_t>(t * 7 + k)] == 0.0f);
  // frames 150 .. 171 are all frame 149
  for (int t = 150 + 20; t < kWindow; ++t)
    for (int p = 0; p < Pj; ++p)
      REQUIRE(joint[static_cast<size_t>(t * Pj + p)] == joint[static_cast<size_t>((149 + 20) * Pj + p)]);
}

TEST_CASE("stage-2 weights: the pair loads together, a mixed or damaged pair is refused", "[method]") {
  namespace fs = std::filesystem;
  auto make = [](std::uint64_t seed) {
    Generator gen(seed);
    InpaintModels m;
    for (const char* part : {"joint", "root"}) {
      nn::InpaintNetOptions o = nn::InpaintNetOptions::preset(part, "flat32");
      o.params = std::string(part) == "joint" ? 8 : 7;
      (std::string(part) == "joint" ? m.joint : m.root) = std::make_unique<nn::InpaintNet>(o, gen);
    }
    return m;
  };
  const std::string dir = (fs::temp_directory_path() / "choreo_test_stage2_pair").string();
  fs::create_directories(dir);
  InpaintModels smoothed = make(1);
  smoothed.residual_sigma = 1.75;
  save_inpaint_models(smoothed, dir + "/a", {{"seed", "1"}});
  save_inpaint_models(make(2), dir + "/b", {{"seed", "2"}});
  const InpaintModels a = load_inpaint_models(dir + "/a");
  CHECK(a.loaded());
  CHECK(a.joint->options.params == 8);
  CHECK(a.residual_sigma == 1.75);
  CHECK(load_inpaint_models(dir + "/b").residual_sigma == 0);
  for (const std::string bad : {"-1", "nan", "2x", "", "40"}) {
    smoothed.joint->save(dir + "/c_joint.safetensors", {{"options", smoothed.joint->options.to_json()}, {"residual_sigma", bad}});
    fs::copy_file(dir + "/a_root.safetensors", dir + "/c_root.safetensors", fs::copy_options::overwrite_existing);
    CHECK_THROWS_WITH(load_inpaint_models(dir + "/c"),
                      Catch::StartsWith(dir + "/c_joint.safetensors: bad 'residual_sigma' metadata '" + bad + "'"));
  }
  // A run killed between the two writes leaves one new file beside an old one.
  fs::copy_file(dir + "/b_root.safetensors", dir + "/a_root.safetensors", fs::copy_options::overwrite_existing);
  CHECK_THROWS_WITH(load_inpaint_models(dir + "/a"), Catch::Contains("different saves"));
  fs::remove_all(dir);
}

TEST_CASE("stage-2 weights: bad options metadata is refused naming the file", "[method]") {
  Generator gen(4);
  nn::InpaintNetOptions o = nn::InpaintNetOptions::preset("root", "flat32");
  const std::string path = (std::filesystem::temp_directory_path() / "choreo_test_stage2_options.safetensors").string();
  nn::InpaintNet(o, gen).save(path, {{"options", o.to_json()}});
  SafetensorsFile f = load_safetensors(path);
  std::filesystem::remove(path);
  CHECK_NOTHROW(inpaint_net_from(f));
  for (const std::string bad : {"{\"params\": 7}", "not json", "{}"}) {
    f.metadata["options"] = bad;
    CHECK_THROWS_AS(inpaint_net_from(f), std::runtime_error);
    CHECK_THROWS_WITH(inpaint_net_from(f), Catch::StartsWith(path + ": bad 'options' metadata: ") && !Catch::Contains("[json.exception"));
  }
}

TEST_CASE("stage-2 weights: options describing a net the file does not hold are refused before it is built", "[method]") {
  Generator gen(7);
  nn::InpaintNetOptions o = nn::InpaintNetOptions::preset("root", "flat32");
  const std::string path = (std::filesystem::temp_directory_path() / "choreo_test_stage2_count.safetensors").string();
  nn::InpaintNet(o, gen).save(path, {{"options", o.to_json()}});
  SafetensorsFile f = load_safetensors(path);
  std::filesystem::remove(path);
  nn::InpaintNetOptions big = o;
  big.hidden = 4096;
  big.frame_layers = 64;
  big.kernel = 63;
  f.metadata["options"] = big.to_json();
  CHECK_THROWS_WITH(inpaint_net_from(f), Catch::StartsWith(path + ": the 'options' metadata describe a model of ") &&
                                             Catch::Contains("but the file holds"));
  big = o;
  big.frames = 1 << 30;
  f.metadata["options"] = big.to_json();
  CHECK_THROWS_WITH(inpaint_net_from(f), Catch::StartsWith(path + ": bad 'options' metadata") && Catch::Contains("frames"));
}

TEST_CASE("mirror_motion: FK of the mirror is the reflected dance with its sides swapped, and twice is the dance", "[method]") {
  const motion::Motion m = test::procedural_dance(120);  // its skeleton is symmetric about y
  const motion::Motion r = mirror_motion(m);
  const motion::Skeleton& s = m.skeleton;
  auto partner = [&](int j) {
    std::string n = s.names[static_cast<size_t>(j)];
    if (n.rfind("Left", 0) == 0) return s.find("Right" + n.substr(4));
    if (n.rfind("Right", 0) == 0) return s.find("Left" + n.substr(5));
    return j;
  };
  double worst = 0;
  for (int f : {0, 37, 119}) {
    const auto p = motion::forward_kinematics(m, f), q = motion::forward_kinematics(r, f);
    for (int j = 0; j < s.size(); ++j) {
      Eigen::Vector3d want = p[static_cast<size_t>(partner(j))];
      want.y() = -want.y();
      worst = std::max(worst, (q[static_cast<size_t>(j)] - want).norm());
    }
  }
  CHECK(worst < 1e-6);
  CHECK(partner(s.find("LeftToe")) == s.find("RightToe"));
  const motion::Motion back = mirror_motion(r);
  double worst_deg = 0;
  for (int f = 0; f < m.frames(); ++f)
    for (int j = 0; j < s.size(); ++j) worst_deg = std::max(worst_deg, motion::geodesic(m.q(f, j), back.q(f, j)) * 180 / M_PI);
  CHECK(worst_deg < 1e-6);
}

TEST_CASE("gap_root_path and gap_feet: the losses see the gap exactly as write_gap writes it", "[method]") {
  const motion::Motion m = test::procedural_dance(400);
  const int Pj = 4 * (m.joints() - 1), start = 100, gs = kGapStart, G = kGap;
  Tensor joint = Tensor::empty({2, kWindow, Pj}), root = Tensor::empty({2, kWindow, 7});
  motion_window(m, start, joint.data(), root.data());
  motion_window(m, start, joint.data() + kWindow * Pj, root.data() + kWindow * 7);
  // Window 1: the root's displacements and the legs disturbed (a prediction that is wrong).
  Generator gen(3);
  for (int t = gs; t <= gs + G; ++t)
    for (int k = 0; k < 3; ++k) root.data()[kWindow * 7 + t * 7 + k] += static_cast<real>(gen.uniform() - 0.5);
  for (int t = gs; t < gs + G; ++t) joint.data()[kWindow * Pj + t * Pj + 4 * (m.skeleton.find("LeftThigh") - 1) + 1] += 0.2f;
  motion::Motion a = m, b = m;
  write_gap(a, start, start + gs, G, joint.data(), root.data());
  write_gap(b, start, start + gs, G, joint.data() + kWindow * Pj, root.data() + kWindow * 7);
  const Tensor path = gap_root_path(root, gs, G), feet = gap_feet(joint, root, m.skeleton, gs, G);
  REQUIRE(path.shape() == Shape{2, G, 3});
  REQUIRE(feet.shape() == Shape{2, G, 4, 3});
  const int foot_ids[4] = {m.skeleton.find("LeftFoot"), m.skeleton.find("RightFoot"), m.skeleton.find("LeftToe"),
                           m.skeleton.find("RightToe")};
  double worst_path = 0, worst_feet = 0, moved = 0;
  for (int i = 0; i < G; ++i) {
    // Distances between the two windows are independent of the window frame's turn and origin.
    Eigen::Vector3d dp;
    for (int k = 0; k < 3; ++k) dp[k] = 10.0 * (path.data()[(G + i) * 3 + k] - path.data()[i * 3 + k]);
    const double want = (b.root_pos[static_cast<size_t>(start + gs + i)] - a.root_pos[static_cast<size_t>(start + gs + i)]).norm();
    worst_path = std::max(worst_path, std::abs(dp.norm() - want));
    const auto pa = motion::forward_kinematics(a, start + gs + i), pb = motion::forward_kinematics(b, start + gs + i);
    for (int f = 0; f < 4; ++f) {
      Eigen::Vector3d df;
      for (int k = 0; k < 3; ++k)
        df[k] = 10.0 * (feet.data()[((G + i) * 4 + f) * 3 + k] - feet.data()[(i * 4 + f) * 3 + k]);
      const double w = (pb[static_cast<size_t>(foot_ids[f])] - pa[static_cast<size_t>(foot_ids[f])]).norm();
      worst_feet = std::max(worst_feet, std::abs(df.norm() - w));
      moved = std::max(moved, w);
    }
  }
  CHECK(moved > 50);          // the disturbance shows (mm)
  CHECK(worst_path < 0.05);   // mm: float storage of cm-per-frame displacements
  CHECK(worst_feet < 0.2);
}

TEST_CASE("train-inpaint options: each recipe choice is checked, the nets start at the blend with --zero-init", "[method]") {
  InpaintTrainOptions o;
  CHECK_NOTHROW(o.validate());
  auto bad = [](auto change, const char* words) {
    InpaintTrainOptions b;
    change(b);
    CHECK_THROWS_WITH(b.validate(), Catch::Contains(words));
  };
  bad([](InpaintTrainOptions& b) { b.gap_input = "noise"; }, "gap input");
  bad([](InpaintTrainOptions& b) { b.loss_region = "feet"; }, "loss region");
  bad([](InpaintTrainOptions& b) { b.gap = 30; }, "multiple of 16");
  bad([](InpaintTrainOptions& b) { b.foot_weight = -1; }, "loss weights");
  bad([](InpaintTrainOptions& b) { b.velocity_weight = std::nan(""); }, "loss weights");
  bad([](InpaintTrainOptions& b) { b.foot_velocity_weight = -0.5; }, "loss weights");
  bad([](InpaintTrainOptions& b) { b.schedule = "plateau"; }, "evaluation interval");
  bad([](InpaintTrainOptions& b) { b.init = "xavier"; }, "init");

  // Zero steps of a zero-initialised pair: exactly the blend, on either input.
  std::vector<motion::Motion> train{test::procedural_dance(300)}, val{test::procedural_dance(400)};
  // The same for Table 3's ablations: without the frame encoder/decoder, and one net for both.
  for (const char* input : {"zeroed", "blend", "no-frame-codec", "one-net"}) {
    InpaintTrainOptions z;
    z.steps = 0;
    z.batch = 1;
    z.init = "he";
    z.zero_init = true;
    const std::string what = input;
    z.gap_input = what == "blend" ? "blend" : "zeroed";
    z.frame_codec = what != "no-frame-codec";
    z.sub_models = what != "one-net";
    INFO(what);
    InpaintModels nets;
    const InpaintReport r = train_inpaint(nets, train, val, z);
    CHECK(nets.gap_input == z.gap_input);
    CHECK(bool(nets.single) == (what == "one-net"));
    if (what == "no-frame-codec") {
      CHECK_FALSE(nets.joint->frame_enc);
      CHECK(nets.joint->options.parameter_count() == static_cast<std::int64_t>(nets.joint->num_parameters()));
    }
    REQUIRE(r.val_windows > 0);
    CHECK(r.val_inpaint.joint_deg == Approx(r.val_linear.joint_deg).epsilon(1e-4));
    CHECK(r.val_inpaint.root_mm == Approx(r.val_linear.root_mm).epsilon(1e-4).margin(0.01));
    CHECK(r.val_inpaint.foot_mm == Approx(r.val_linear.foot_mm).epsilon(1e-4).margin(0.01));
    CHECK(r.val_linear.skate_mm_s > 0);
    CHECK(r.val_inpaint.skate_mm_s == Approx(r.val_linear.skate_mm_s).epsilon(1e-3).margin(0.1));
    CHECK(r.val_linear.jerk_m_s3 > 0);
    CHECK(r.val_inpaint.jerk_m_s3 == Approx(r.val_linear.jerk_m_s3).epsilon(1e-2));
  }
}

TEST_CASE("smooth_in_time: a normalised Gaussian along the window's frames", "[method]") {
  const index_t B = 2, T = 32, P = 3;
  Tensor y = Tensor::empty({B, T, P});
  for (index_t i = 0; i < y.numel(); ++i) y.data()[i] = static_cast<real>(((i / P) % 2 ? 1.0 : -1.0) + 0.25 * (i % P));
  const Tensor same = smooth_in_time(y, 0);
  for (index_t i = 0; i < y.numel(); ++i) REQUIRE(same.data()[i] == y.data()[i]);
  const Tensor s = smooth_in_time(y, 2);
  REQUIRE(s.size(0) == B);
  REQUIRE(s.size(1) == T);
  REQUIRE(s.size(2) == P);
  // The frame-to-frame alternation (±1) is all but gone, each channel's offset (0.25·p) stays:
  // rows sum to one, so a constant passes unchanged.
  for (index_t b = 0; b < B; ++b)
    for (index_t t = 6; t < T - 6; ++t)
      for (index_t p = 0; p < P; ++p) {
        CHECK(std::abs(s.data()[(b * T + t) * P + p] - 0.25 * double(p)) < 1e-3);
      }
  // By hand at one interior frame.
  double num = 0, den = 0;
  for (index_t u = 0; u < T; ++u) {
    const double w = std::exp(-0.5 * double((10 - u) * (10 - u)) / 4.0);
    num += w * y.data()[(1 * T + u) * P + 2], den += w;
  }
  CHECK(s.data()[(1 * T + 10) * P + 2] == Approx(num / den).margin(1e-5));
}

TEST_CASE("train-inpaint temporal terms: they train and move the nets off the blend; the low-pass takes jitter out", "[method]") {
  std::vector<motion::Motion> train{test::procedural_dance(300)}, val{test::procedural_dance(400)};
  auto run = [&](double velocity, double foot_velocity) {
    InpaintTrainOptions o;
    o.steps = 3;
    o.batch = 2;
    o.init = "he";
    o.zero_init = true;
    o.loss_region = "gap";
    o.frame_codec = false;
    o.velocity_weight = velocity;
    o.foot_velocity_weight = foot_velocity;
    InpaintModels nets;
    return train_inpaint(nets, train, val, o).val_inpaint;
  };
  const InpaintScores none = run(0, 0), both = run(1, 1), feet = run(0, 1);
  // Untrained He nets (not zero-initialised) jitter; the low-pass takes most of it out.
  auto untrained = [&](double sigma) {
    InpaintTrainOptions o;
    o.steps = 0;
    o.init = "he";
    o.frame_codec = false;
    o.residual_sigma = sigma;
    InpaintModels nets;
    const InpaintScores r = train_inpaint(nets, train, val, o).val_inpaint;
    CHECK(nets.residual_sigma == sigma);
    return r;
  };
  const InpaintScores raw = untrained(0), smooth = untrained(2);
  CHECK(smooth.jerk_m_s3 < 0.5 * raw.jerk_m_s3);
  // Each term changes the gradient, so the nets after three steps differ.
  CHECK(both.joint_deg != none.joint_deg);
  CHECK(feet.root_mm != none.root_mm);
  CHECK(std::isfinite(both.skate_mm_s));
}
