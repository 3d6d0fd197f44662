// Stage 2's tensors on a procedural dance: a window written back into its own gap restores the
// motion (rotations and the root path), and windows past the motion's ends repeat its end frames.
#include <catch2/catch.hpp>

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
  save_inpaint_models(make(1), dir + "/a", {{"seed", "1"}});
  save_inpaint_models(make(2), dir + "/b", {{"seed", "2"}});
  const InpaintModels a = load_inpaint_models(dir + "/a");
  CHECK(a.loaded());
  CHECK(a.joint->options.params == 8);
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
