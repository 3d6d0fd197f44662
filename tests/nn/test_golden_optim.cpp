// Golden parity with torch.optim: SGD / Adam / RMSprop trajectories on a fixed quadratic, and the
// learning rates ReduceLROnPlateau sets on a fixed metric sequence (tools/make_golden.py).
#include <catch2/catch.hpp>

#include <memory>
#include <nlohmann/json.hpp>

#include "core/optim.h"
#include "tests/nn/golden.h"

using namespace choreo;
using choreo::test::expect_close;
using choreo::test::golden;

namespace {

std::unique_ptr<Optimizer> make(const nlohmann::json& spec, Tensor& w) {
  const auto& o = spec["options"];
  const std::string kind = spec["optimizer"];
  if (kind == "SGD") {
    SGDOptions s;
    s.lr = o.value("lr", s.lr);
    s.momentum = o.value("momentum", 0.0);
    s.dampening = o.value("dampening", 0.0);
    s.weight_decay = o.value("weight_decay", 0.0);
    s.nesterov = o.value("nesterov", false);
    return std::make_unique<SGD>(std::vector<Tensor>{w}, s);
  }
  if (kind == "Adam") {
    AdamOptions a;  // defaults are torch's: only what the case sets is overridden
    a.lr = o.value("lr", a.lr);
    if (o.contains("betas")) {
      a.beta1 = o["betas"][0];
      a.beta2 = o["betas"][1];
    }
    a.weight_decay = o.value("weight_decay", 0.0);
    a.amsgrad = o.value("amsgrad", false);
    return std::make_unique<Adam>(std::vector<Tensor>{w}, a);
  }
  RMSpropOptions r;
  r.lr = o.value("lr", r.lr);
  r.alpha = o.value("alpha", r.alpha);
  r.centered = o.value("centered", false);
  r.momentum = o.value("momentum", 0.0);
  r.weight_decay = o.value("weight_decay", 0.0);
  return std::make_unique<RMSprop>(std::vector<Tensor>{w}, r);
}

}  // namespace

TEST_CASE("golden: SGD, Adam and RMSprop trajectories match torch.optim", "[golden][optim]") {
  auto g = golden("optim");
  const Tensor& c = g.at("quad.c");
  const Tensor& t = g.at("quad.t");
  int checked = 0;
  for (const char* name : {"sgd_momentum", "sgd_nesterov_wd", "sgd_dampening", "adam", "adam_amsgrad_wd", "rmsprop",
                           "rmsprop_centered_momentum"}) {
    auto spec = nlohmann::json::parse(g.metadata.at(name));
    Tensor w = g.at("quad.w0").detach();
    w.set_requires_grad(true);
    auto opt = make(spec, w);
    CHECK(opt->kind() == spec["optimizer"].get<std::string>());
    const Tensor& traj = g.at(std::string(name) + ".traj");
    const index_t n = w.numel();
    for (int s = 0; s < spec["steps"].get<int>(); ++s) {
      real* gr = w.grad();
      for (index_t i = 0; i < n; ++i) gr[i] = (real(2) * c.data()[i]) * (w.data()[i] - t.data()[i]);
      opt->step();
      Tensor expect = Tensor::from({n}, std::vector<real>(traj.data() + s * n, traj.data() + (s + 1) * n));
      expect_close(std::string(name) + " step " + std::to_string(s + 1), w, expect);
    }
    ++checked;
  }
  CHECK(checked == 7);
}

TEST_CASE("golden: ReduceLROnPlateau learning rates match torch", "[golden][optim]") {
  auto g = golden("optim");
  const Tensor& metrics = g.at("plateau.metrics");
  for (const char* name : {"plateau_min_rel", "plateau_max_abs", "plateau_default"}) {
    auto kw = nlohmann::json::parse(g.metadata.at(name));
    ReduceLROnPlateauOptions o;
    if (kw.value("mode", "min") == "max") o.mode = ReduceLROnPlateauOptions::Mode::Max;
    if (kw.value("threshold_mode", "rel") == "abs") o.threshold_mode = ReduceLROnPlateauOptions::ThresholdMode::Abs;
    o.factor = kw.value("factor", o.factor);
    o.patience = kw.value("patience", o.patience);
    o.threshold = kw.value("threshold", o.threshold);
    o.cooldown = kw.value("cooldown", o.cooldown);
    o.min_lr = kw.value("min_lr", o.min_lr);
    Tensor w = Tensor::zeros({1}, true);
    SGD opt(std::vector<Tensor>{w}, SGDOptions{1.0});
    ReduceLROnPlateau sched(opt, o);
    Tensor lrs = Tensor::zeros({metrics.numel()});
    int reductions = 0;
    for (index_t i = 0; i < metrics.numel(); ++i) {
      reductions += sched.step(metrics.data()[i]);
      lrs.data()[i] = static_cast<real>(opt.lr());
    }
    expect_close(name, lrs, g.at(std::string(name) + ".lr"), 1e-6);
    CHECK(reductions > 0);  // each case exercises at least one reduction
  }
}
