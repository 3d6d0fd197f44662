// The closed-form root model (root_ridge.h) on procedural dances whose root sways sideways at one
// frequency: the gap's path is then a linear function of the context's, which the blend cannot
// follow and a ridge fit can. Also its file format and its place in train-inpaint.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>

#include "apps/method/root_ridge.h"
#include "apps/method/stage2.h"
#include "apps/method/stage2_weights.h"
#include "motion/blend.h"
#include "tests/motion/procedural.h"

using namespace choreo;
using namespace choreo::method;

namespace {

// A procedural dance travelling along +x while swaying sideways: amplitude and phase vary by motion.
motion::Motion swaying_dance(int k, int frames = 600) {
  motion::Motion m = test::procedural_dance(frames);
  const double amplitude = 120 + 40 * k, phase = 0.9 * k;
  for (int f = 0; f < frames; ++f)
    m.root_pos[static_cast<size_t>(f)].y() += amplitude * std::sin(2 * M_PI * 0.6 * f / m.fps + phase);
  return m;
}

// Mean root error (mm) over the gap of the window at `start` for the blend and for the ridge model.
std::pair<double, double> gap_root_errors(nn::Linear& ridge, const motion::Motion& m, int start, int G) {
  const int T = G + 2 * kGapStart, Pj = 4 * (m.joints() - 1);
  std::vector<float> bj(static_cast<size_t>(T * Pj)), br(static_cast<size_t>(T * 7));
  blended_window(m, start, T, kGapStart, G, bj.data(), br.data());
  apply_root_ridge(ridge, 1, br.data());
  const motion::Motion truth = m.slice(start, T);
  motion::Motion lin = truth;
  motion::blend_linear(lin, kGapStart, G);
  motion::Motion pred = lin;
  write_gap(pred, 0, kGapStart, G, bj.data(), br.data());
  double e_lin = 0, e_pred = 0;
  for (int f = kGapStart; f < kGapStart + G; ++f) {
    e_lin += (lin.root_pos[static_cast<size_t>(f)] - truth.root_pos[static_cast<size_t>(f)]).norm() / G;
    e_pred += (pred.root_pos[static_cast<size_t>(f)] - truth.root_pos[static_cast<size_t>(f)]).norm() / G;
  }
  return {e_lin, e_pred};
}

// train-inpaint options for a short ridge-root run on 16-frame gaps (the penalty fixed: the
// validation of the penalty is the first case's).
InpaintTrainOptions ridge_run(int steps) {
  InpaintTrainOptions o;
  o.steps = steps;
  o.batch = 2;
  o.gap = 16;
  o.zero_init = true;
  o.root_model = "ridge";
  o.ridge_lambda = 1e-3;
  return o;
}

}  // namespace

TEST_CASE("root ridge: validation picks a penalty, and the fit follows a sway the blend cuts through", "[method]") {
  std::vector<motion::Motion> motions;
  for (int k = 0; k < 7; ++k) motions.push_back(swaying_dance(k));
  std::vector<const motion::Motion*> train;
  for (int k = 0; k < 6; ++k) train.push_back(&motions[static_cast<size_t>(k)]);
  RootRidgeOptions o;
  o.gap = 16;
  o.context = 8;
  const RootRidgeFit fit = fit_root_ridge(train, o);
  REQUIRE(fit.linear);
  CHECK(fit.linear->options.in_features() == (16 + 2 * 8) * 7);
  CHECK(fit.linear->options.out_features() == 17 * 7);
  CHECK(root_ridge_gap(*fit.linear) == 16);
  CHECK(root_ridge_context(*fit.linear) == 8);
  CHECK(fit.windows == 6 * ((600 - 144) / 4 + 1));
  // Every penalty of the grid was validated, the chosen one is the best, and it beats the blend.
  REQUIRE(fit.cv_rms.size() == RootRidgeOptions::lambda_grid().size());
  double best = INFINITY;
  for (const auto& [lambda, rms] : fit.cv_rms) best = std::min(best, rms);
  for (const auto& [lambda, rms] : fit.cv_rms)
    if (lambda == fit.lambda) CHECK(rms == best);
  CHECK(best < 0.2 * fit.cv_blend_rms);

  // On the held-out dance the gap's root path follows the sway.
  double lin = 0, ridge = 0;
  for (int start = 0; start + 144 <= 600; start += 37) {
    const auto [l, r] = gap_root_errors(*fit.linear, motions[6], start, 16);
    lin += l, ridge += r;
  }
  CHECK(lin > 50);  // the sway is real: the blend misses by centimetres
  CHECK(ridge < 0.2 * lin);

  // A fixed penalty skips validation; the fit is the same bytes every time.
  o.lambda = fit.lambda;
  const RootRidgeFit again = fit_root_ridge(train, o);
  CHECK(again.cv_rms.empty());
  CHECK(again.lambda == fit.lambda);
  const Tensor& w1 = fit.linear->weight;
  const Tensor& w2 = again.linear->weight;
  CHECK(std::equal(w1.data(), w1.data() + w1.numel(), w2.data()));

  // With two modes the correction's path over the gap is a sum of the first two sines, and its
  // displacements add up to nothing (the path meets the frame after the gap on its own).
  o.modes = 2;
  const RootRidgeFit two = fit_root_ridge(train, o);
  std::vector<float> bj(static_cast<size_t>(144 * 4 * (motions[6].joints() - 1))), br(144 * 7);
  blended_window(motions[6], 100, 144, kGapStart, 16, bj.data(), br.data());
  std::vector<float> corrected = br;
  apply_root_ridge(*two.linear, 1, corrected.data());
  for (int c = 0; c < 3; ++c) {
    std::vector<double> path;
    double p = 0, s11 = 0, s22 = 0, s1p = 0, s2p = 0;
    for (int k = 0; k <= 16; ++k) {
      p += double(corrected[static_cast<size_t>((kGapStart + k) * 7 + c)]) - br[static_cast<size_t>((kGapStart + k) * 7 + c)];
      if (k < 16) path.push_back(p);
    }
    CHECK(std::abs(p) < 1e-4);
    for (int i = 0; i < 16; ++i) {
      const double a = std::sin(M_PI * (i + 1) / 17), b = std::sin(2 * M_PI * (i + 1) / 17);
      s11 += a * a, s22 += b * b, s1p += a * path[static_cast<size_t>(i)], s2p += b * path[static_cast<size_t>(i)];
    }
    double off = 0, size = 0;
    for (int i = 0; i < 16; ++i) {
      const double fit2 = s1p / s11 * std::sin(M_PI * (i + 1) / 17) + s2p / s22 * std::sin(2 * M_PI * (i + 1) / 17);
      off = std::max(off, std::abs(path[static_cast<size_t>(i)] - fit2));
      size = std::max(size, std::abs(path[static_cast<size_t>(i)]));
    }
    CHECK(off <= 1e-3 * size + 1e-5);
  }
  o.modes = 8;

  o.modes = 0;
  CHECK_THROWS_WITH(fit_root_ridge(train, o), Catch::Contains("at least one mode"));
  o.modes = 8;
  o.context = 0;
  CHECK_THROWS_WITH(fit_root_ridge(train, o), Catch::Contains("context"));
  o.context = 8;
  CHECK_THROWS_WITH(fit_root_ridge(train, o, {0, 1}), Catch::Contains("one group per capture"));
}

TEST_CASE("root ridge: saved as the root of the pair, loaded back, a wrong shape refused naming the file", "[method]") {
  namespace fs = std::filesystem;
  Generator gen(3);
  InpaintModels m;
  nn::InpaintNetOptions jo = nn::InpaintNetOptions::preset("joint", "flat32");
  jo.params = 8;
  m.joint = std::make_unique<nn::InpaintNet>(jo, gen);
  m.root_ridge = std::make_shared<nn::Linear>(nn::LinearOptions((16 + 2 * 8) * 7, 17 * 7), gen);
  const std::string dir = (fs::temp_directory_path() / "choreo_test_root_ridge").string();
  fs::create_directories(dir);
  save_inpaint_models(m, dir + "/r", {});
  const InpaintModels back = load_inpaint_models(dir + "/r");
  REQUIRE(back.root_ridge);
  CHECK(!back.root);
  CHECK(back.loaded());
  const Tensor& w = back.root_ridge->weight;
  CHECK(std::equal(w.data(), w.data() + w.numel(), m.root_ridge->weight.data()));

  nn::Linear wrong(nn::LinearOptions(50, 17 * 7), gen);  // 50 is not (G + 2C)·7
  wrong.save(dir + "/r_root.safetensors", {{"root_model", "ridge"}});
  CHECK_THROWS_WITH(load_inpaint_models(dir + "/r"), Catch::StartsWith(dir + "/r_root.safetensors: root ridge: a Linear(50, 119)"));
  m.root_ridge->save(dir + "/r_root.safetensors", {{"root_model", "cubic"}});
  CHECK_THROWS_WITH(load_inpaint_models(dir + "/r"), Catch::StartsWith(dir + "/r_root.safetensors: bad 'root_model' metadata 'cubic'"));
  fs::remove_all(dir);
}

TEST_CASE("train-inpaint with a ridge root: the root is fitted first, only the joint net trains", "[method]") {
  std::vector<motion::Motion> train, val;
  for (int k = 0; k < 5; ++k) train.push_back(swaying_dance(k, 400));
  val.push_back(swaying_dance(6, 400));
  InpaintTrainOptions o = ridge_run(2);
  InpaintModels models;
  const InpaintReport r = train_inpaint(models, train, val, o);
  REQUIRE(models.root_ridge);
  CHECK(!models.root);
  CHECK(root_ridge_gap(*models.root_ridge) == 16);
  CHECK(r.val_inpaint.root_mm < 0.5 * r.val_linear.root_mm);
  CHECK_THROWS_WITH(evaluate_inpaint(models, val, 32), Catch::Contains("fitted for gaps of 16 frames, not 32"));

  // No steps: the fit alone, the zero-initialised joint net giving the blend's joints.
  o.steps = 0;
  InpaintModels fit_only;
  const InpaintReport f = train_inpaint(fit_only, train, val, o);
  CHECK(f.steps == 0);
  CHECK(f.val_inpaint.joint_deg == Approx(f.val_linear.joint_deg).epsilon(1e-6));  // to float storage
  CHECK(f.val_inpaint.root_mm == r.val_inpaint.root_mm);  // the same fit as with steps
  o.steps = 2;

  o.sub_models = false;
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("a ridge root needs the two sub-models"));
  o.sub_models = true;
  o.root_model = "spline";
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("root model must be unet or ridge"));
  o.root_model = "ridge";
  o.ridge_context = 65;
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("ridge context must be 1 to 64 frames"));
  o.ridge_context = 16;
  o.ridge_modes = 0;
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("ridge modes must be at least 1"));
}

TEST_CASE("train-inpaint with a ridge root resumes to the bytes of an unbroken run", "[method]") {
  namespace fs = std::filesystem;
  std::vector<motion::Motion> train, val;
  for (int k = 0; k < 5; ++k) train.push_back(swaying_dance(k, 400));
  InpaintTrainOptions o = ridge_run(4);
  const std::string dir = (fs::temp_directory_path() / "choreo_test_ridge_resume").string();
  fs::create_directories(dir);
  o.checkpoint.path = dir + "/run.ckpt";
  o.checkpoint.every = 2;  // the run leaves its step-2 checkpoint
  InpaintModels whole;
  train_inpaint(whole, train, val, o);
  o.checkpoint.resume = true;
  InpaintModels resumed;  // everything from the checkpoint and a fresh fit of the root
  train_inpaint(resumed, train, val, o);
  REQUIRE(resumed.root_ridge);
  for (const auto& [a, b] : {std::pair<nn::Module*, nn::Module*>{whole.joint.get(), resumed.joint.get()},
                             {whole.root_ridge.get(), resumed.root_ridge.get()}}) {
    const auto pa = a->named_parameters(), pb = b->named_parameters();
    REQUIRE(pa.size() == pb.size());
    for (size_t k = 0; k < pa.size(); ++k)
      CHECK(std::equal(pa[k].second.data(), pa[k].second.data() + pa[k].second.numel(), pb[k].second.data()));
  }
  fs::remove_all(dir);
}
