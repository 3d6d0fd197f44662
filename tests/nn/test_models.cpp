// The modules and the two networks: PyTorch names, shapes and order (against the names torch itself
// produced, tests/golden/models.safetensors), default-init distributions, forward shapes, the
// step API, and state-dict save/load with its validation.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "core/autograd.h"
#include "core/ops.h"
#include "nn/cau_predictor.h"
#include "nn/inpaint_net.h"
#include "tests/nn/golden.h"

using namespace choreo;
using namespace choreo::nn;

namespace {

// The torch module's [[name, shape], ...] must equal ours, in order.
void check_names(const Module& m, const std::string& key) {
  auto g = test::golden("models");
  auto expect = nlohmann::json::parse(g.metadata.at(key));
  auto mine = m.named_parameters();
  INFO(key);
  REQUIRE(mine.size() == expect.size());
  for (size_t i = 0; i < mine.size(); ++i) {
    INFO("parameter " << i);
    CHECK(mine[i].first == expect[i][0].get<std::string>());
    CHECK(mine[i].second.shape().vec() == expect[i][1].get<std::vector<index_t>>());
  }
}

void check_uniform(const Tensor& t, double bound, const std::string& what) {
  INFO(what << " " << t.shape().str() << " bound " << bound);
  double mx = 0, sum = 0, sq = 0;
  for (index_t i = 0; i < t.numel(); ++i) {
    const double v = t.data()[i];
    mx = std::max(mx, std::abs(v));
    sum += v;
    sq += v * v;
  }
  const double n = static_cast<double>(t.numel());
  CHECK(mx <= bound * (1 + 1e-6));
  CHECK(mx >= bound * 0.9);  // the draws reach near the edge (n is large in every use here)
  CHECK(std::abs(sum / n) < 4 * bound / std::sqrt(3 * n));           // mean 0
  CHECK(sq / n == Approx(bound * bound / 3).epsilon(0.15));           // variance bound²/3
}

}  // namespace

TEST_CASE("nn: CAUPredictor has torch_ref's parameter names, shapes and count", "[nn][models]") {
  Generator gen(0);
  CAUPredictor m(CAUPredictorOptions{}, gen);
  check_names(m, "cau");
  CHECK(m.num_parameters() == 308775);
  CHECK(m.enc->num_parameters() == 189952);
  CHECK(m.options.sod() == 164);
  CHECK(m.options.enc_out_length() == 32);
}

TEST_CASE("nn: InpaintNet has torch_ref's names and shapes for both parts and both U-Net plans", "[nn][models]") {
  Generator gen(0);
  for (std::string part : {"joint", "root"})
    for (std::string plan : {"flat32", "32-64-128-256"}) {
      InpaintNet m(InpaintNetOptions::preset(part, plan), gen);
      check_names(m, "inpaint_" + part + "_" + plan);
      CHECK(m.options.plan_name() == plan);
    }
  CHECK_THROWS_WITH(InpaintNetOptions::preset("tail"), Catch::Contains("unknown part"));
  CHECK_THROWS_WITH(InpaintNetOptions::preset("joint", "64"), Catch::Contains("unknown U-Net plan"));
}

TEST_CASE("nn: the options' parameter_count is what the built model holds", "[nn][models]") {
  auto held = [](const Module& m) {
    std::int64_t n = 0;
    for (const auto& [name, p] : m.named_parameters()) n += p.numel();
    return n;
  };
  Generator gen(5);
  for (const char* decoder : {"gru", "mlp", "music"}) {
    CAUPredictorOptions o;
    o.decoder = decoder;
    CHECK(o.parameter_count() == held(CAUPredictor(o, gen)));
    o.window = 77;
    o.enc_channels = {3, 5};
    o.kernel = 3;
    o.stride = 3;
    o.m_dim = 6;
    o.emb_dim = 4;
    o.hidden = 9;
    o.vocab = 11;
    CHECK(o.parameter_count() == held(CAUPredictor(o, gen)));
  }
  for (const char* part : {"joint", "root"})
    for (const char* plan : {"flat32", "32-64-128-256"}) {
      const InpaintNetOptions o = InpaintNetOptions::preset(part, plan);
      CHECK(o.parameter_count() == held(InpaintNet(o, gen)));
    }
  InpaintNetOptions o;
  o.params = 5;
  o.frames = 8;
  o.feat = 3;
  o.feat_pad = 4;
  o.hidden = 6;
  o.frame_layers = 2;
  o.kernel = 5;
  o.unet_channels = {3, 7};
  o.bottleneck = 4;
  CHECK(o.parameter_count() == held(InpaintNet(o, gen)));
  o.hidden = 1 << 20;
  CHECK_THROWS_AS(o.parameter_count(), std::invalid_argument);  // validated, as the constructor does
}

TEST_CASE("nn: options JSON with a number no int holds is refused naming the field", "[nn][models]") {
  nlohmann::json c = nlohmann::json::parse(CAUPredictorOptions().to_json());
  c["window"] = 1e20;
  CHECK_THROWS_WITH(CAUPredictorOptions::from_json(c.dump()), Catch::Contains("window is a number with a fraction (1e+20)"));
  c["window"] = 1000;
  c["enc_channels"][1] = 32.5;
  CHECK_THROWS_WITH(CAUPredictorOptions::from_json(c.dump()), Catch::Contains("enc_channels[1] is a number with a fraction (32.5)"));
  c["enc_channels"][1] = 32.0;  // a whole number written with a point is still that number
  CHECK(CAUPredictorOptions::from_json(c.dump()).to_json() == CAUPredictorOptions().to_json());
  nlohmann::json i = nlohmann::json::parse(InpaintNetOptions().to_json());
  i["hidden"] = -1e19;
  CHECK_THROWS_WITH(InpaintNetOptions::from_json(i.dump()), Catch::Contains("hidden is a number with a fraction (-1e+19)"));
}

TEST_CASE("nn: default initialisation follows PyTorch's distributions", "[nn][init]") {
  Generator gen(3);
  Linear lin(LinearOptions(2048, 64), gen);
  check_uniform(lin.weight, 1 / std::sqrt(2048.0), "Linear weight");
  Linear lin2(LinearOptions(30, 4000), gen);
  check_uniform(lin2.bias, 1 / std::sqrt(30.0), "Linear bias");
  Conv1d c1(Conv1dOptions(14, 32, 5), gen);
  check_uniform(c1.weight, 1 / std::sqrt(14.0 * 5), "Conv1d weight");
  Conv2d c2(Conv2dOptions(32, 64, 3), gen);
  check_uniform(c2.weight, 1 / std::sqrt(32.0 * 9), "Conv2d weight");
  // ConvTranspose2d weight [Ci, Co, k, k]: torch's fan_in is dim 1 · k·k = Co·k·k.
  ConvTranspose2d ct(ConvTranspose2dOptions(256, 128, 2).stride(2), gen);
  CHECK(ct.weight.shape() == Shape({256, 128, 2, 2}));
  check_uniform(ct.weight, 1 / std::sqrt(128.0 * 4), "ConvTranspose2d weight");
  GRU gru(GRUOptions(192, 64), gen);
  for (auto& [n, p] : gru.named_parameters()) check_uniform(p, 1 / 8.0, "GRU " + n);
  Embedding emb(EmbeddingOptions(167, 128), gen);
  double s = 0, sq = 0;
  for (index_t i = 0; i < emb.weight.numel(); ++i) {
    s += emb.weight.data()[i];
    sq += emb.weight.data()[i] * emb.weight.data()[i];
  }
  const double n = static_cast<double>(emb.weight.numel());
  CHECK(std::abs(s / n) < 0.03);
  CHECK(sq / n == Approx(1.0).epsilon(0.05));
}

TEST_CASE("nn: same seed gives the same initial weights, a different seed different ones", "[nn][init]") {
  auto params_of = [](std::uint64_t seed) {
    Generator gen(seed);
    CAUPredictor m(CAUPredictorOptions{}, gen);
    std::vector<real> all;
    for (auto& [n, p] : m.named_parameters()) {
      auto v = p.to_vector();
      all.insert(all.end(), v.begin(), v.end());
    }
    return all;
  };
  auto a = params_of(5), b = params_of(5), c = params_of(6);
  CHECK(a == b);
  CHECK(a != c);
}

TEST_CASE("nn: CAUPredictor forward, encode and step agree (teacher forcing = stepping)", "[nn][models]") {
  Generator gen(1);
  CAUPredictorOptions o;
  o.window = 200;  // a short window keeps the test quick; the architecture is otherwise the default
  CAUPredictor m(o, gen);
  CHECK(m.options.enc_out_length() == 7);
  const index_t B = 2, T = 3;
  Tensor w = Tensor::empty({B, T, 14, 200});
  fill_normal(w, 0, 1, gen);
  std::vector<int> y = {164, 5, 9, 164, 100, 0};
  Tensor logp = m.forward(w, y);
  REQUIRE(logp.shape() == Shape({B, T, 167}));
  for (index_t r = 0; r < B * T; ++r) {  // rows are log-probabilities
    double s = 0;
    for (index_t v = 0; v < 167; ++v) s += std::exp(static_cast<double>(logp.data()[r * 167 + v]));
    CHECK(s == Approx(1.0).epsilon(1e-4));
  }
  NoGradGuard ng;
  Tensor m_all = m.encode(reshape(w, {B * T, 14, 200}));  // [B·T, 64]
  Tensor h;
  for (index_t t = 0; t < T; ++t) {
    // m_t for every sequence b at step t: rows b·T + t.
    Tensor mt = Tensor::empty({B, 64});
    for (index_t b = 0; b < B; ++b)
      std::copy(m_all.data() + (b * T + t) * 64, m_all.data() + (b * T + t + 1) * 64, mt.data() + b * 64);
    auto [lp, h2] = m.step(mt, {y[static_cast<size_t>(t)], y[static_cast<size_t>(T + t)]}, h);
    h = h2;
    REQUIRE(h.shape() == Shape({1, B, 64}));
    for (index_t b = 0; b < B; ++b)
      for (index_t v = 0; v < 167; ++v)
        CHECK(lp.data()[b * 167 + v] == Approx(logp.data()[(b * T + t) * 167 + v]).margin(1e-4));
  }
  CHECK_THROWS_WITH(m.forward(w, {1, 2}), Catch::Contains("previous tokens"));
  CHECK_THROWS_WITH(m.forward(w, {0, 0, 0, 0, 0, 167}), Catch::Contains("token id 167"));
  CHECK_THROWS_WITH(m.encode(Tensor::zeros({1, 12, 200})), Catch::Contains("[N, 14, 200]"));
}

TEST_CASE("nn: InpaintNet maps [N, 192, P] to [N, 192, P] and backprops into every parameter", "[nn][models]") {
  Generator gen(2);
  InpaintNet m(InpaintNetOptions::preset("root"), gen);
  Tensor x = Tensor::empty({1, 192, 7});
  fill_normal(x, 0, 1, gen);
  Tensor y = m.forward(x);
  REQUIRE(y.shape() == Shape({1, 192, 7}));
  mean(square(y)).backward();
  for (auto& [n, p] : m.named_parameters()) {
    INFO(n);
    REQUIRE(p.has_grad());
    double s = 0;
    for (index_t i = 0; i < p.numel(); ++i) s += std::abs(p.grad_or_null()[i]);
    CHECK(s > 0);
  }
  CHECK_THROWS_WITH(m.forward(Tensor::zeros({1, 190, 7})), Catch::Contains("[N, 192, 7]"));
}

TEST_CASE("nn: state dict save/load round-trips and rejects mismatches naming file and tensor", "[nn][state]") {
  std::string dir = test::make_temp_dir("nn");
  Generator g1(1), g2(2);
  InpaintNetOptions o = InpaintNetOptions::preset("root");
  InpaintNet a(o, g1), b(o, g2);
  const std::string p = dir + "/root.safetensors";
  a.save(p, {{"config", o.to_json()}});
  b.load(p);
  auto pa = a.named_parameters(), pb = b.named_parameters();
  for (size_t i = 0; i < pa.size(); ++i) CHECK(pa[i].second.to_vector() == pb[i].second.to_vector());
  CHECK(InpaintNetOptions::from_json(load_safetensors(p).metadata.at("config")).to_json() == o.to_json());

  Generator g3(3);
  InpaintNet joint(InpaintNetOptions::preset("joint"), g3);
  CHECK_THROWS_WITH(joint.load(p), Catch::StartsWith(p + ": frame_enc.0.weight: shape [128, 7, 3]") &&
                                       Catch::Contains("[128, 96, 3]"));
  CAUPredictor cau(CAUPredictorOptions{}, g3);
  CHECK_THROWS_WITH(cau.load(p), Catch::Contains(p + ": enc.convs.0.weight: missing"));
  // strict: an extra tensor is an error; not strict: ignored. All-or-nothing on failure.
  auto sd = a.state_dict();
  sd.emplace_back("extra.weight", Tensor::zeros({2}));
  save_safetensors(p, sd);
  Generator g4(4);
  InpaintNet c(o, g4);
  auto before = c.named_parameters()[0].second.to_vector();
  CHECK_THROWS_WITH(c.load(p), Catch::Contains("extra.weight: unexpected"));
  CHECK(c.named_parameters()[0].second.to_vector() == before);
  c.load_state_dict(load_safetensors(p), "", false);
  CHECK(c.named_parameters()[0].second.to_vector() == a.named_parameters()[0].second.to_vector());
  std::filesystem::remove_all(dir);
}
