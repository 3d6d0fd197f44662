// Whole-model cases: the InpaintNet training step (joint P = 96 with the geodesic loss, root P = 7 with
// L1; batch 48, T = 192, Adam lr 1e-3) and inference at batch 1 and 48, for both U-Net plans; the
// CAUPredictor training step (8 sequences × 60 steps, each step its own 1000×14 window, RMSprop
// lr 1e-3) and 60-step greedy inference at batch 1 (each window encoded inside the loop, as
// `choreo dance` does). Shapes and hyper-parameters as peers/torch_ref/{motion,cau}_model.py.
//
// Validation, before timing: the engine's forward at batch 1 equals a forward composed from the
// reference kernels (benchmarks/model_ref.h); training cases then take three steps on their batch and
// require a finite loss that decreases. Greedy inference must pick the reference's tokens.
// FLOPs follow torch_ref/flops.py: forward = 2·MACs of the convolutions/linears/GRU, step = 3×.
#include <cmath>
#include <memory>
#include <string>

#include "benchmarks/case_util.h"
#include "benchmarks/harness.h"
#include "benchmarks/model_ref.h"
#include "benchmarks/op_cases.h"
#include "core/autograd.h"
#include "core/ops.h"
#include "core/optim.h"
#include "nn/cau_predictor.h"
#include "nn/inpaint_net.h"

namespace choreo::bench {
namespace {

constexpr index_t kFrames = 192, kGap0 = 64, kGap1 = 128;

// ---- InpaintNet -----------------------------------------------------------------------------------

// gt [N, T, P]: unit quaternions (joint) or small velocities + a unit quaternion (root); x = gt with
// the gap frames zeroed.
void make_motion_batch(index_t N, int P, Generator& gen, Tensor& x, Tensor& gt) {
  gt = randn({N, kFrames, P}, gen);
  real* g = gt.data();
  for (index_t f = 0; f < N * kFrames; ++f) {
    real* row = g + f * P;
    const int q0 = P == 96 ? 0 : 3;
    if (P != 96)
      for (int i = 0; i < 3; ++i) row[i] *= real(0.1);
    for (int q = q0; q + 4 <= P; q += 4) {
      real* v = row + q;
      const real n = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2] + v[3] * v[3]);
      for (int i = 0; i < 4; ++i) v[i] /= n;
    }
  }
  x = gt.clone();
  for (index_t n = 0; n < N; ++n)
    std::fill(x.data() + (n * kFrames + kGap0) * P, x.data() + (n * kFrames + kGap1) * P, real(0));
}

struct InpaintState {
  std::shared_ptr<nn::InpaintNet> model;
  std::unique_ptr<Adam> opt;
  Tensor x, gt, gt_q;
  double last_loss = 0;
  void build(const nn::InpaintNetOptions& o, index_t N, bool train, std::uint64_t seed) {
    Generator gen(seed);
    model = std::make_shared<nn::InpaintNet>(o, gen);
    Generator data_gen(seed + 1000);
    make_motion_batch(N, o.params, data_gen, x, gt);
    if (o.params == 96) gt_q = reshape(gt, {N, kFrames, 24, 4});
    if (train) {
      AdamOptions ao;
      ao.lr = 1e-3;
      opt = std::make_unique<Adam>(model->named_parameters(), ao);
      model->train();
    } else {
      opt.reset();
      model->eval();
    }
  }
  Tensor loss_of(const Tensor& out) {
    if (model->options.params == 96)
      return geodesic_loss(reshape(out, {out.size(0), kFrames, 24, 4}), gt_q, Reduction::Sum);
    return l1_loss(out, gt);
  }
  void train_step() {
    opt->zero_grad();
    Tensor loss = loss_of(model->forward(x));
    last_loss = loss.item();
    loss.backward();
    opt->step();
  }
  void infer() {
    NoGradGuard ng;
    Tensor out = model->forward(x);
    last_loss = out.data()[0];
  }
};

std::string validate_inpaint_forward(nn::InpaintNet& m, const Tensor& x) {
  const index_t T = x.size(1), P = x.size(2);
  Tensor x1 = Tensor::empty({1, T, P});
  std::copy(x.data(), x.data() + T * P, x1.data());
  Tensor got;
  {
    NoGradGuard ng;
    got = m.forward(x1);
  }
  const std::vector<real> want = inpaint_forward_ref(m, std::vector<real>(x1.data(), x1.data() + T * P));
  return opcases::compare_values("forward vs reference composition", got.data(), want.data(), T * P, 1e-4);
}

void register_inpaint(const std::string& part, const std::string& plan) {
  const nn::InpaintNetOptions o = nn::InpaintNetOptions::preset(part, plan);
  const double macs = inpaint_macs_per_sample(o);
  const std::string tag = "inpaint_" + part + (plan == "flat32" ? "" : "_unet256");
  {
    auto st = std::make_shared<InpaintState>();
    Case c;
    c.name = tag + "_train";
    c.shapes = "x 48x192x" + std::to_string(o.params) + ", U-Net " + plan + ", Adam";
    c.flops = 3 * 48 * 2 * macs;
    c.setup = [st, o](const Context& ctx) { st->build(o, 48, true, ctx.seed); };
    c.validate = [st] {
      std::string err = validate_inpaint_forward(*st->model, st->x);
      double first = 0;
      for (int s = 0; s < 3; ++s) {
        st->train_step();
        if (s == 0) first = st->last_loss;
      }
      st->model->train();
      st->opt->zero_grad();
      Tensor l;
      {
        NoGradGuard ng;
        l = st->loss_of(st->model->forward(st->x));
      }
      const double after = l.item();
      if (!std::isfinite(first) || !std::isfinite(after) || !(after < first))
        err = opcases::join_failures(err, "loss did not decrease over 3 steps: " + std::to_string(first) + " -> " + std::to_string(after));
      return err;
    };
    c.run = [st] { st->train_step(); };
    c.params = [st] { return st->model->named_parameters(); };
    c.teardown = [st] { *st = InpaintState(); };
    registry().push_back(std::move(c));
  }
  for (index_t N : {index_t(1), index_t(48)}) {
    auto st = std::make_shared<InpaintState>();
    Case c;
    c.name = tag + "_infer_b" + std::to_string(N);
    c.shapes = "x " + std::to_string(N) + "x192x" + std::to_string(o.params) + ", U-Net " + plan;
    c.flops = double(N) * 2 * macs;
    c.setup = [st, o, N](const Context& ctx) { st->build(o, N, false, ctx.seed); };
    c.validate = [st] { return validate_inpaint_forward(*st->model, st->x); };
    c.run = [st] { st->infer(); };
    c.teardown = [st] { *st = InpaintState(); };
    registry().push_back(std::move(c));
  }
}

// ---- CAUPredictor ---------------------------------------------------------------------------------

struct CauState {
  std::shared_ptr<nn::CAUPredictor> model;
  std::unique_ptr<RMSprop> opt;
  Tensor windows;                  // train [B, T, C, W]; infer [T, C, W]
  std::vector<int> y_prev, target;  // [B·T]
  std::vector<int> tokens;          // inference output
  std::vector<real> logp;           // inference log-probs [T, V]
  Tensor window1;                   // [1, C, W] scratch for the inference loop
  index_t B = 8, T = 60;
  double last_loss = 0;
  void build(bool train, std::uint64_t seed) {
    Generator gen(seed);
    model = std::make_shared<nn::CAUPredictor>(nn::CAUPredictorOptions(), gen);
    const auto& o = model->options;
    Generator data_gen(seed + 1000);
    if (train) {
      windows = randn({B, T, o.in_channels, o.window}, data_gen);
      target.resize(static_cast<size_t>(B * T));
      y_prev.resize(target.size());
      for (auto& t : target) t = static_cast<int>(data_gen.randint(static_cast<std::uint32_t>(o.vocab)));
      for (index_t b = 0; b < B; ++b)
        for (index_t t = 0; t < T; ++t)
          y_prev[static_cast<size_t>(b * T + t)] = t == 0 ? o.sod() : target[static_cast<size_t>(b * T + t - 1)];
      RMSpropOptions ro;
      ro.lr = 1e-3;
      opt = std::make_unique<RMSprop>(model->named_parameters(), ro);
      model->train();
    } else {
      windows = randn({T, o.in_channels, o.window}, data_gen);
      window1 = Tensor::empty({1, o.in_channels, o.window});
      model->eval();
    }
  }
  Tensor loss() {
    Tensor lp = model->forward(windows, y_prev);
    return nll_loss(reshape(lp, {B * T, model->options.vocab}), target);
  }
  void train_step() {
    opt->zero_grad();
    Tensor l = loss();
    last_loss = l.item();
    l.backward();
    opt->step();
  }
  void infer() {
    NoGradGuard ng;
    const auto& o = model->options;
    const index_t win = index_t(o.in_channels) * o.window, V = o.vocab;
    Tensor h;
    int y = o.sod();
    tokens.clear();
    logp.resize(static_cast<size_t>(T * V));
    for (index_t t = 0; t < T; ++t) {
      std::copy(windows.data() + t * win, windows.data() + (t + 1) * win, window1.data());
      auto [lp, hn] = model->step(model->encode(window1), {y}, h);
      h = hn;
      const real* p = lp.data();
      std::copy(p, p + V, logp.begin() + t * V);
      y = static_cast<int>(std::max_element(p, p + V) - p);
      tokens.push_back(y);
    }
  }
};

void register_cau() {
  const nn::CAUPredictorOptions o;
  const double macs = cau_macs_per_step(o);
  {
    auto st = std::make_shared<CauState>();
    Case c;
    c.name = "cau_train";
    c.shapes = "8 seq x 60 steps, windows 480x14x1000, RMSprop";
    c.flops = 3 * 2 * 8 * 60 * macs;
    c.setup = [st](const Context& ctx) { st->build(true, ctx.seed); };
    c.validate = [st] {
      CauState& s = *st;
      const auto& op = s.model->options;
      // Sequence 0 teacher-forced against the reference composition.
      std::vector<int> y0(s.y_prev.begin(), s.y_prev.begin() + s.T);
      Tensor w0 = Tensor::empty({1, s.T, op.in_channels, op.window});
      std::copy(s.windows.data(), s.windows.data() + w0.numel(), w0.data());
      Tensor got;
      {
        NoGradGuard ng;
        got = s.model->forward(w0, y0);
      }
      const std::vector<real> want = cau_forward_ref(*s.model, w0.data(), y0);
      std::string err = opcases::compare_values("log-probs vs reference composition", got.data(), want.data(), got.numel(), 1e-4);
      double first = 0;
      for (int k = 0; k < 3; ++k) {
        s.train_step();
        if (k == 0) first = s.last_loss;
      }
      double after;
      {
        NoGradGuard ng;
        after = s.loss().item();
      }
      if (!std::isfinite(first) || !std::isfinite(after) || !(after < first))
        err = opcases::join_failures(err, "loss did not decrease over 3 steps: " + std::to_string(first) + " -> " + std::to_string(after));
      return err;
    };
    c.run = [st] { st->train_step(); };
    c.params = [st] { return st->model->named_parameters(); };
    c.teardown = [st] { *st = CauState(); };
    registry().push_back(std::move(c));
  }
  {
    auto st = std::make_shared<CauState>();
    Case c;
    c.name = "cau_infer_b1";
    c.shapes = "batch 1, 60 greedy steps, window per step";
    c.flops = 2 * 60 * macs;
    c.setup = [st](const Context& ctx) { st->build(false, ctx.seed); };
    c.validate = [st] {
      CauState& s = *st;
      s.infer();
      std::vector<real> want;
      std::vector<int> want_tokens;
      cau_greedy_ref(*s.model, s.windows.data(), static_cast<int>(s.T), want, want_tokens);
      std::string err = opcases::compare_values("log-probs vs reference composition", s.logp.data(), want.data(),
                                static_cast<index_t>(want.size()), 1e-4);
      if (want_tokens != s.tokens) err = opcases::join_failures(err, "greedy tokens differ from the reference decoding");
      return err;
    };
    c.run = [st] { st->infer(); };
    c.teardown = [st] { *st = CauState(); };
    registry().push_back(std::move(c));
  }
}

struct RegisterModels {
  RegisterModels() {
    register_inpaint("joint", "flat32");
    register_inpaint("root", "flat32");
    register_inpaint("joint", "32-64-128-256");
    register_inpaint("root", "32-64-128-256");
    register_cau();
  }
} register_models;

}  // namespace
}  // namespace choreo::bench
