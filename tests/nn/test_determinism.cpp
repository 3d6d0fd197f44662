// Determinism is a feature: a few training steps of both networks (real architectures, small
// batches) give bit-identical parameters at 1 and 2 threads; and a run resumed from a checkpoint
// continues bit-identically to one that never stopped.
#include <catch2/catch.hpp>

#include <cstring>
#include <filesystem>
#include <functional>
#include <limits>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "core/ops.h"
#include "core/optim.h"
#include "nn/cau_predictor.h"
#include "nn/checkpoint.h"
#include "nn/inpaint_net.h"
#include "tests/support/shared_data.h"
#include "tests/support/thread_scope.h"

using namespace choreo;
using namespace choreo::nn;

namespace {

using choreo::test::ThreadScope;

std::vector<real> flat(const Module& m) {
  std::vector<real> all;
  for (auto& [n, p] : m.named_parameters()) {
    auto v = p.to_vector();
    all.insert(all.end(), v.begin(), v.end());
  }
  return all;
}

bool bit_identical(const std::vector<real>& a, const std::vector<real>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(real)) == 0;
}

// One CAU batch: B sequences × T steps of [14, 1000] windows, random targets, SOD-shifted inputs.
struct CauBatch {
  Tensor windows;
  std::vector<int> y_prev, target;
};
CauBatch cau_batch(const CAUPredictorOptions& o, index_t B, index_t T, Generator& gen) {
  CauBatch b;
  b.windows = Tensor::empty({B, T, o.in_channels, o.window});
  fill_normal(b.windows, 0, 1, gen);
  for (index_t i = 0; i < B; ++i)
    for (index_t t = 0; t < T; ++t) {
      b.target.push_back(static_cast<int>(gen.randint(static_cast<std::uint32_t>(o.vocab - 3))));  // a CAU id
      b.y_prev.push_back(t == 0 ? o.sod() : b.target[b.target.size() - 2]);  // teacher forcing: y_{t-1}
    }
  return b;
}

void cau_step(CAUPredictor& m, Optimizer& opt, const CauBatch& b, index_t B, index_t T) {
  opt.zero_grad();
  Tensor logp = m.forward(b.windows, b.y_prev);
  Tensor loss = nll_loss(reshape(logp, {B * T, m.options.vocab}), b.target);
  loss.backward();
  clip_grad_norm(m.parameters(), 5.0);
  opt.step();
}

// One inpainting batch: N clips of unit quaternions, the middle 64 frames zeroed in the input.
std::pair<Tensor, Tensor> joint_batch(index_t N, Generator& gen) {
  Tensor gt = Tensor::empty({N, 192, 96});
  fill_normal(gt, 0, 1, gen);
  for (index_t q = 0; q < gt.numel() / 4; ++q) {
    real* p = gt.data() + 4 * q;
    const real n = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2] + p[3] * p[3]);
    for (int j = 0; j < 4; ++j) p[j] /= n;
  }
  Tensor x = gt.detach();
  for (index_t i = 0; i < N; ++i) std::memset(x.data() + (i * 192 + 64) * 96, 0, 64 * 96 * sizeof(real));
  return {x, gt};
}

void joint_step(InpaintNet& m, Optimizer& opt, const Tensor& x, const Tensor& gt) {
  opt.zero_grad();
  const index_t N = x.size(0);
  Tensor out = m.forward(x);
  Tensor loss = geodesic_loss(reshape(out, {N, 192, 24, 4}), reshape(gt, {N, 192, 24, 4}));
  loss.backward();
  opt.step();
}

std::vector<real> train_cau(int threads, int steps) {
  ThreadScope ts(threads);
  Generator gen(11);
  CAUPredictor m(CAUPredictorOptions{}, gen);
  RMSprop opt(m.named_parameters(), RMSpropOptions{1e-3});
  auto b = cau_batch(m.options, 2, 3, gen);
  for (int s = 0; s < steps; ++s) cau_step(m, opt, b, 2, 3);
  return flat(m);
}

std::vector<real> train_joint(int threads, int steps) {
  ThreadScope ts(threads);
  Generator gen(12);
  InpaintNet m(InpaintNetOptions::preset("joint", "flat32"), gen);
  Adam opt(m.named_parameters(), AdamOptions{});
  auto [x, gt] = joint_batch(2, gen);
  for (int s = 0; s < steps; ++s) joint_step(m, opt, x, gt);
  return flat(m);
}

}  // namespace

TEST_CASE("determinism: CAUPredictor training is bit-identical at 1 and 2 threads", "[determinism]") {
  auto init = train_cau(1, 0);
  auto one = train_cau(1, 3), two = train_cau(2, 3);
  CHECK_FALSE(bit_identical(init, one));  // training moved the weights
  CHECK(bit_identical(one, two));
}

TEST_CASE("determinism: InpaintNet (joint, geodesic, Adam) training is bit-identical at 1 and 2 threads",
          "[determinism]") {
  auto init = train_joint(1, 0);
  auto one = train_joint(1, 2), two = train_joint(2, 2);
  CHECK_FALSE(bit_identical(init, one));
  CHECK(bit_identical(one, two));
}

TEST_CASE("checkpoint: resuming from a checkpoint continues bit-identically", "[determinism][checkpoint]") {
  const std::string dir = test::make_temp_dir("ckpt");
  const std::string path = dir + "/cau.ckpt.safetensors";
  CAUPredictorOptions o;
  o.window = 200;  // shorter windows keep this quick; the resume logic is what is tested
  auto run = [&](int steps, CAUPredictor& m, Optimizer& opt, ReduceLROnPlateau& sched, Generator& gen) {
    for (int s = 0; s < steps; ++s) {
      auto b = cau_batch(o, 2, 3, gen);  // data drawn from the training generator: its offset matters
      cau_step(m, opt, b, 2, 3);
      sched.step(1.0);  // a flat metric: the scheduler reduces the lr along the way
    }
  };
  ReduceLROnPlateauOptions po;
  po.patience = 1;
  // Uninterrupted: 6 steps.
  Generator g1(21);
  CAUPredictor a(o, g1);
  Adam oa(a.named_parameters(), AdamOptions{1e-2});
  ReduceLROnPlateau sa(oa, po);
  run(6, a, oa, sa, g1);
  // Interrupted after 3, saved, rebuilt from the checkpoint alone, 3 more.
  Generator g2(21);
  {
    CAUPredictor b(o, g2);
    Adam ob(b.named_parameters(), AdamOptions{1e-2});
    ReduceLROnPlateau sb(ob, po);
    run(3, b, ob, sb, g2);
    save_checkpoint(path, b, &ob, CheckpointInfo{b.type(), o.to_json(), 3, g2.seed(), g2.offset(), {{"note", "x"}}}, &sb);
  }
  CheckpointInfo info = read_checkpoint_info(path);
  CHECK(info.model_type == "CAUPredictor");
  CHECK(info.step == 3);
  CHECK(info.extra.at("note") == "x");
  Generator dummy(999);
  CAUPredictor c(CAUPredictorOptions::from_json(info.config_json), dummy);
  Adam oc(c.named_parameters(), AdamOptions{});
  ReduceLROnPlateau sc(oc, po);
  load_checkpoint(path, c, &oc, &sc);
  Generator g3(0);
  g3.set_state(info.seed, info.rng_offset);
  run(3, c, oc, sc, g3);
  CHECK(oc.lr() == oa.lr());
  CHECK(oa.lr() < 1e-2);
  CHECK(bit_identical(flat(a), flat(c)));

  // Validation: wrong model type, weights-only file asked for optimizer state, not a checkpoint.
  Generator g4(1);
  InpaintNet wrong(InpaintNetOptions::preset("root"), g4);
  CHECK_THROWS_WITH(load_checkpoint(path, wrong), Catch::Contains(path + ": checkpoint holds a CAUPredictor"));
  const std::string wpath = dir + "/weights.safetensors";
  save_checkpoint(wpath, c, nullptr, CheckpointInfo{c.type(), o.to_json(), 0, 1, 0, {}});
  CHECK_THROWS_WITH(load_checkpoint(wpath, c, &oc), Catch::Contains("no optimizer state"));
  c.save(wpath);
  CHECK_THROWS_WITH(load_checkpoint(wpath, c), Catch::Contains("not a choreo checkpoint"));
  std::filesystem::remove_all(dir);
}

TEST_CASE("checkpoint: the caller's extra tensors come back by name and value, and nothing else is accepted",
          "[checkpoint]") {
  const std::string dir = test::make_temp_dir("ckpt-extra");
  const std::string path = dir + "/c.safetensors";
  Generator gen(3);
  InpaintNet m(InpaintNetOptions::preset("root"), gen);
  Tensor kept = Tensor::empty({2, 3});
  for (index_t i = 0; i < kept.numel(); ++i) kept.data()[i] = static_cast<real>(0.25 * static_cast<double>(i) - 1);
  CheckpointInfo info{m.type(), m.options.to_json(), 5, 3, 7, {{"k", "v"}}, {{"best.w", kept}}};
  save_checkpoint(path, m, nullptr, info);
  const CheckpointInfo back = load_checkpoint(path, m);
  REQUIRE(back.tensors.size() == 1);
  CHECK(back.tensors[0].first == "best.w");
  CHECK(back.tensors[0].second.shape() == kept.shape());
  for (index_t i = 0; i < kept.numel(); ++i) CHECK(back.tensors[0].second.data()[i] == kept.data()[i]);
  CHECK(read_checkpoint_info(path).tensors.size() == 1);
  // A tensor outside model./optim./extra. is still refused.
  SafetensorsFile f = load_safetensors(path);
  f.tensors.emplace_back("stray", kept);
  save_safetensors(path, f.tensors, f.metadata);
  CHECK_THROWS_WITH(load_checkpoint(path, m), Catch::Contains(path + ": stray: unexpected tensor"));
  std::filesystem::remove_all(dir);
}

TEST_CASE("checkpoint: a step beyond what a long holds is refused, not wrapped", "[checkpoint]") {
  const std::string dir = test::make_temp_dir("ckpt-step");
  const std::string path = dir + "/c.safetensors";
  Generator gen(3);
  InpaintNet m(InpaintNetOptions::preset("root"), gen);
  save_checkpoint(path, m, nullptr, CheckpointInfo{m.type(), m.options.to_json(), 5, 3, 7, {}, {}});
  SafetensorsFile f = load_safetensors(path);
  f.metadata["step"] = "9223372036854775807";  // LONG_MAX: still a step
  CHECK(checkpoint_info(f).step == std::numeric_limits<long>::max());
  f.metadata["step"] = "9223372036854775808";  // LONG_MAX + 1: refused, not wrapped negative
  CHECK_THROWS_WITH(checkpoint_info(f), Catch::Contains(path) && Catch::Contains("'step' is out of range"));
  std::filesystem::remove_all(dir);
}
