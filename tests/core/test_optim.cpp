// Optimizers against hand-computed updates, state export/import, the plateau scheduler's counters and
// gradient clipping. (Step-by-step parity with torch.optim is in tests/nn/test_golden_optim.cpp.)
#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>

#include "core/optim.h"
#include "core/safetensors.h"
#include "tests/support/shared_data.h"

using namespace choreo;

namespace {
// Sets grad = w (the gradient of 0.5·|w|²).
void quad_grad(Tensor& w) {
  real* g = w.grad();
  for (index_t i = 0; i < w.numel(); ++i) g[i] = w.data()[i];
}
}  // namespace

TEST_CASE("optim: SGD with momentum, dampening and nesterov matches the hand-computed update", "[optim]") {
  Tensor w = Tensor::from({2}, {1.0f, -2.0f}, true);
  SGD opt({w}, SGDOptions{0.1, 0.9, 0.0, 0.0, false, false});
  quad_grad(w);
  opt.step();  // buf = g = w0; w1 = w0 - 0.1·w0
  CHECK(w.data()[0] == Approx(0.9));
  quad_grad(w);
  opt.step();  // buf = 0.9·1 + 0.9 = 1.8; w2 = 0.9 - 0.18
  CHECK(w.data()[0] == Approx(0.72));
  CHECK(w.data()[1] == Approx(-1.44));

  Tensor u = Tensor::from({1}, {1.0f}, true);
  SGD nest({u}, SGDOptions{0.1, 0.5, 0.0, 0.1, true, false});
  quad_grad(u);
  nest.step();  // d = 1 + 0.1·1 = 1.1; buf = 1.1; upd = 1.1 + 0.5·1.1 = 1.65
  CHECK(u.data()[0] == Approx(1 - 0.165));
  CHECK_THROWS_AS(SGD({u}, SGDOptions{0.1, 0.0, 0.0, 0.0, true, false}), std::invalid_argument);
  CHECK_THROWS_AS(SGD({u}, SGDOptions{-1.0}), std::invalid_argument);
}

TEST_CASE("optim: Adam's first steps follow the bias-corrected formula, amsgrad keeps the max", "[optim]") {
  Tensor w = Tensor::from({1}, {2.0f}, true);
  Adam opt({w}, AdamOptions{});
  CHECK(opt.lr() == 1e-3);
  w.grad()[0] = 4;
  opt.step();  // m̂ = 4, v̂ = 16 → Δ = lr·4/(4+1e-8)
  CHECK(w.data()[0] == Approx(2.0 - 1e-3).epsilon(1e-7));
  w.grad()[0] = -2;
  opt.step();
  const double m = 0.9 * 0.4 + 0.1 * -2, v = 0.999 * 0.016 + 0.001 * 4;
  const double upd = 1e-3 / (1 - 0.81) * m / (std::sqrt(v) / std::sqrt(1 - 0.999 * 0.999) + 1e-8);
  CHECK(w.data()[0] == Approx(2.0 - 1e-3 - upd).epsilon(1e-6));

  Tensor a = Tensor::from({1}, {0.0f}, true);
  AdamOptions ao;
  ao.amsgrad = true;
  Adam ams({a}, ao);
  a.grad()[0] = 10;
  ams.step();
  a.grad()[0] = 0.1f;
  ams.step();
  NamedTensors st;
  ams.export_state("", st);
  REQUIRE(st.size() == 3);
  CHECK(st[2].first == "0.max_exp_avg_sq");
  CHECK(st[2].second.data()[0] == Approx(0.001 * 100));  // the max of v over both steps (step 1's)
}

TEST_CASE("optim: RMSprop plain, centered and with momentum", "[optim]") {
  Tensor w = Tensor::from({1}, {1.0f}, true);
  RMSprop opt({w}, RMSpropOptions{});
  CHECK(opt.lr() == 1e-2);
  w.grad()[0] = 2;
  opt.step();  // sq = 0.01·4 = 0.04 → Δ = 0.01·2/(0.2+1e-8)
  CHECK(w.data()[0] == Approx(1 - 0.1).epsilon(1e-6));

  Tensor c = Tensor::from({1}, {1.0f}, true);
  RMSpropOptions co;
  co.centered = true;
  co.momentum = 0.5;
  RMSprop cen({c}, co);
  c.grad()[0] = 2;
  cen.step();  // sq = 0.04, ga = 0.02, avg = sqrt(0.04 - 0.0004); buf = 2/avg
  const double avg = std::sqrt(0.04 - 0.0004) + 1e-8;
  CHECK(c.data()[0] == Approx(1 - 0.01 * 2 / avg).epsilon(1e-6));
  c.grad()[0] = 2;
  const double before = c.data()[0];
  cen.step();
  const double sq = 0.99 * 0.04 + 0.01 * 4, ga = 0.99 * 0.02 + 0.01 * 2;
  const double avg2 = std::sqrt(sq - ga * ga) + 1e-8;
  CHECK(c.data()[0] == Approx(before - 0.01 * (0.5 * 2 / avg + 2 / avg2)).epsilon(1e-6));
}

TEST_CASE("optim: a parameter without a gradient is skipped and its step does not advance", "[optim]") {
  Tensor a = Tensor::from({1}, {1.0f}, true), b = Tensor::from({1}, {1.0f}, true);
  Adam opt({{"a", a}, {"b", b}});
  a.grad()[0] = 1;
  opt.step();
  CHECK(a.data()[0] != 1.0f);
  CHECK(b.data()[0] == 1.0f);
  NamedTensors st;
  std::string js = opt.export_state("opt.", st);
  CHECK(st.size() == 2);  // only a's buffers
  CHECK(js.find("\"step\":1") != std::string::npos);
  CHECK(js.find("\"step\":0") != std::string::npos);
}

TEST_CASE("optim: exported state resumes bit-identically, mismatches are clear errors", "[optim]") {
  std::string dir = test::make_temp_dir("optim");
  auto make = [] { return Tensor::from({3}, {1.0f, -0.5f, 2.0f}, true); };
  Tensor w1 = make();
  Adam full({{"w", w1}}, AdamOptions{0.05});
  for (int s = 0; s < 6; ++s) {
    quad_grad(w1);
    full.step();
  }
  Tensor w2 = make();
  Adam first({{"w", w2}}, AdamOptions{0.05});
  for (int s = 0; s < 3; ++s) {
    quad_grad(w2);
    first.step();
  }
  NamedTensors tensors{{"w", w2}};
  std::string js = first.export_state("optim.", tensors);
  std::string path = dir + "/ck.safetensors";
  save_safetensors(path, tensors, {{"optim", js}});
  SafetensorsFile f = load_safetensors(path);
  Tensor w3 = f.at("w").detach();
  w3.set_requires_grad(true);
  Adam resumed({{"w", w3}}, AdamOptions{0.7});
  resumed.import_state("optim.", f, f.metadata.at("optim"));
  CHECK(resumed.lr() == 0.05);  // hyper-parameters come from the checkpoint
  for (int s = 0; s < 3; ++s) {
    quad_grad(w3);
    resumed.step();
  }
  CHECK(w3.to_vector() == w1.to_vector());

  SGD sgd({{"w", w3}});
  CHECK_THROWS_WITH(sgd.import_state("optim.", f, f.metadata.at("optim")),
                    Catch::Contains(path) && Catch::Contains("saved for Adam"));
  Tensor other = Tensor::zeros({3}, true);
  Adam renamed({{"v", other}});
  CHECK_THROWS_WITH(renamed.import_state("optim.", f, f.metadata.at("optim")), Catch::Contains("'w' in the file but 'v' here"));
  Tensor wrong = Tensor::zeros({4}, true);
  Adam reshaped({{"w", wrong}});
  CHECK_THROWS_WITH(reshaped.import_state("optim.", f, f.metadata.at("optim")), Catch::Contains("has shape [3]"));
  CHECK_THROWS_WITH(reshaped.import_state("optim.", f, "{nope"), Catch::Contains("not valid JSON"));
  // The JSON library's own texts are put in words, without its "[json.exception...]" prefix.
  for (const char* bad : {"{nope", "{\"kind\": 5}", "[]"})
    CHECK_THROWS_WITH(reshaped.import_state("optim.", f, bad), Catch::StartsWith(path + ": optimizer state: ") && !Catch::Contains("json.exception"));
  // A step count that no integer holds is refused by name (it was cast to long: undefined).
  nlohmann::json bad = nlohmann::json::parse(f.metadata.at("optim"));
  bad["state"][0]["step"] = 1e30;
  Adam big({{"w", w3}});
  CHECK_THROWS_WITH(big.import_state("optim.", f, bad.dump()), Catch::Contains(path) && Catch::Contains("'step' is 1e+30"));
  std::filesystem::remove_all(dir);
}

TEST_CASE("optim: scheduler state with counters no integer holds is refused by name", "[optim]") {
  Tensor w = Tensor::zeros({1}, true);
  SGD opt({w}, SGDOptions{1.0});
  ReduceLROnPlateau sched(opt);
  nlohmann::json state = nlohmann::json::parse(sched.export_state());
  CHECK_NOTHROW(sched.import_state(state.dump(), "ck"));
  for (const char* key : {"num_bad_epochs", "cooldown_counter", "last_epoch"}) {
    nlohmann::json bad = state;
    bad[key] = 1e20;
    CHECK_THROWS_WITH(sched.import_state(bad.dump(), "ck"), Catch::StartsWith("ck: scheduler state: '" + std::string(key) + "' is 1e+20"));
    bad[key] = 2.5;
    CHECK_THROWS_WITH(sched.import_state(bad.dump(), "ck"), Catch::Contains("not an integer"));
  }
}

TEST_CASE("optim: ReduceLROnPlateau counts bad epochs, reduces, cools down and respects min_lr", "[optim]") {
  Tensor w = Tensor::zeros({1}, true);
  SGD opt({w}, SGDOptions{1.0});
  ReduceLROnPlateauOptions o;
  o.patience = 2;
  o.factor = 0.5;
  o.cooldown = 1;
  o.min_lr = 0.3;
  ReduceLROnPlateau sched(opt, o);
  // epoch: 1 best; 2,3 bad (=2, not > patience); 4 bad → reduce to 0.5, cooldown 1
  const double losses[] = {1.0, 1.0, 0.99995, 2.0, 2.0, 2.0, 2.0, 2.0, 2.0, 2.0};
  std::vector<double> lrs;
  for (double l : losses) {
    sched.step(l);
    lrs.push_back(opt.lr());
  }
  // 0.99995 is not better than 1.0 by 1e-4 relative. Epoch 5 in cooldown (bad reset), 6,7 bad,
  // 8 → reduce to max(0.25, 0.3) = 0.3; then 0.3·0.5 < min_lr and 0.3 − 0.3 < eps: no more change.
  CHECK(lrs == std::vector<double>{1, 1, 1, 0.5, 0.5, 0.5, 0.5, 0.3, 0.3, 0.3});
  CHECK(sched.best() == 1.0);
  std::string st = sched.export_state();
  ReduceLROnPlateau copy(opt, o);
  copy.import_state(st, "x");
  for (const char* bad : {"{nope", "{\"num_bad_epochs\": \"two\"}", "{}"})
    CHECK_THROWS_WITH(ReduceLROnPlateau(opt, o).import_state(bad, "x"),
                      Catch::StartsWith("x: scheduler state: ") && !Catch::Contains("json.exception"));
  CHECK(copy.num_bad_epochs() == sched.num_bad_epochs());
  CHECK(copy.cooldown_counter() == sched.cooldown_counter());
  CHECK(copy.best() == sched.best());
  CHECK(copy.last_epoch() == 10);

  ReduceLROnPlateauOptions mx;
  mx.mode = ReduceLROnPlateauOptions::Mode::Max;
  mx.patience = 0;
  ReduceLROnPlateau up(opt, mx);
  opt.set_lr(1.0);
  CHECK_FALSE(up.step(0.5));
  CHECK(up.step(0.5));  // not better → 1 bad > 0
  CHECK(opt.lr() == Approx(0.1));
}

TEST_CASE("optim: clip_grad_norm returns the total L2 norm and scales only when above", "[optim]") {
  Tensor a = Tensor::from({2}, {0, 0}, true), b = Tensor::from({1}, {0}, true), c = Tensor::zeros({5}, true);
  a.grad()[0] = 3;
  a.grad()[1] = 0;
  b.grad()[0] = 4;
  double n = clip_grad_norm(std::vector<Tensor>{a, b, c}, 10.0);  // c has no grad buffer: skipped
  CHECK(n == Approx(5.0));
  CHECK(a.grad()[0] == 3);
  n = clip_grad_norm(std::vector<Tensor>{a, b}, 1.0);
  CHECK(n == Approx(5.0));
  CHECK(a.grad()[0] == Approx(3.0 / (5 + 1e-6)));
  CHECK(b.grad()[0] == Approx(4.0 / (5 + 1e-6)));
  // A large tensor (many blocks) gives the same norm as the closed form.
  Tensor big = Tensor::zeros({300000}, true);
  for (index_t i = 0; i < big.numel(); ++i) big.grad()[i] = 0.5f;
  CHECK(clip_grad_norm(std::vector<Tensor>{big}, 1e9) == Approx(0.5 * std::sqrt(300000.0)));
}
