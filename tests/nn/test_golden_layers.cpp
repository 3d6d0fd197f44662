// Golden parity with PyTorch for the layer modules (forward + every gradient) and the losses.
// The golden files come from tools/make_golden.py (float64 torch from float32-exact inputs).
#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include "core/ops.h"
#include "nn/gru.h"
#include "nn/layers.h"
#include "tests/nn/golden.h"

using namespace choreo;
using namespace choreo::nn;
using choreo::test::expect_close;
using choreo::test::golden;
using choreo::test::leaf;

namespace {

// Copies golden w / b into the module's parameters, runs forward on x, backprops the golden seed
// and compares output and the x / weight / bias gradients.
void check_module(const SafetensorsFile& g, const std::string& c, Module& m, Tensor& weight, Tensor& bias) {
  weight.copy_from(g.at(c + ".w"));
  if (bias.defined()) bias.copy_from(g.at(c + ".b"));
  Tensor x = leaf(g, c + ".x");
  Tensor y = m.forward(x);
  expect_close(c + " output", y, g.at(c + ".out0"));
  y.backward(g.at(c + ".seed0"));
  expect_close(c + " grad x", x.grad_tensor(), g.at(c + ".grad_x"));
  expect_close(c + " grad weight", weight.grad_tensor(), g.at(c + ".grad_w"));
  if (bias.defined()) expect_close(c + " grad bias", bias.grad_tensor(), g.at(c + ".grad_b"));
}

nlohmann::json cfg(const SafetensorsFile& g, const std::string& c) { return nlohmann::json::parse(g.metadata.at(c)); }

}  // namespace

TEST_CASE("golden: Linear (2-D and 3-D input) matches torch", "[golden]") {
  auto g = golden("layers");
  Generator gen(1);
  for (std::string c : {"linear", "linear3d"}) {
    Linear lin(LinearOptions(5, 4), gen);
    check_module(g, c, lin, lin.weight, lin.bias);
  }
}

TEST_CASE("golden: Conv1d with stride, padding and dilation matches torch", "[golden]") {
  auto g = golden("layers");
  Generator gen(1);
  for (std::string c : {"conv1d_s2p1d2", "conv1d_s1p2k5", "conv1d_s2p2k5"}) {
    auto j = cfg(g, c);
    const int k = static_cast<int>(g.at(c + ".w").size(2));
    Conv1d conv(Conv1dOptions(3, 4, k).stride(j["stride"]).padding(j["padding"]).dilation(j["dilation"]), gen);
    check_module(g, c, conv, conv.weight, conv.bias);
  }
}

TEST_CASE("golden: Conv2d matches torch", "[golden]") {
  auto g = golden("layers");
  Generator gen(1);
  for (std::string c : {"conv2d_s1p1", "conv2d_s2p1", "conv2d_k1"}) {
    auto j = cfg(g, c);
    const int k = static_cast<int>(g.at(c + ".w").size(2));
    Conv2d conv(Conv2dOptions(3, 4, k).stride(j["stride"]).padding(j["padding"]), gen);
    check_module(g, c, conv, conv.weight, conv.bias);
  }
}

TEST_CASE("golden: ConvTranspose2d matches torch", "[golden]") {
  auto g = golden("layers");
  Generator gen(1);
  for (std::string c : {"convt2d_s2", "convt2d_s1p1"}) {
    auto j = cfg(g, c);
    const Tensor& w = g.at(c + ".w");
    ConvTranspose2d conv(ConvTranspose2dOptions(w.size(0), w.size(1), static_cast<int>(w.size(2)))
                             .stride(j["stride"])
                             .padding(j["padding"]),
                         gen);
    check_module(g, c, conv, conv.weight, conv.bias);
  }
}

TEST_CASE("golden: MaxPool2d matches torch", "[golden]") {
  auto g = golden("layers");
  MaxPool2d pool(MaxPool2dOptions(2));
  Tensor x = leaf(g, "maxpool2d.x");
  Tensor y = pool.forward(x);
  expect_close("maxpool output", y, g.at("maxpool2d.out0"));
  y.backward(g.at("maxpool2d.seed0"));
  expect_close("maxpool grad x", x.grad_tensor(), g.at("maxpool2d.grad_x"));
}

TEST_CASE("golden: GRU with h0 matches torch (outputs, h_n and all six gradients)", "[golden]") {
  auto g = golden("layers");
  Generator gen(1);
  GRU gru(GRUOptions(4, 3), gen);
  auto named = gru.named_parameters();
  REQUIRE(named.size() == 4);
  CHECK(named[0].first == "weight_ih_l0");
  CHECK(named[1].first == "weight_hh_l0");
  CHECK(named[2].first == "bias_ih_l0");
  CHECK(named[3].first == "bias_hh_l0");
  const char* keys[] = {"w_ih", "w_hh", "b_ih", "b_hh"};
  for (int i = 0; i < 4; ++i) named[static_cast<size_t>(i)].second.copy_from(g.at(std::string("gru.") + keys[i]));
  Tensor x = leaf(g, "gru.x"), h0 = leaf(g, "gru.h0");
  auto [out, hn] = gru.forward(x, h0);
  expect_close("gru output", out, g.at("gru.out0"));
  expect_close("gru h_n", hn, g.at("gru.out1"));
  Tensor loss = add(sum(mul(out, g.at("gru.seed0"))), sum(mul(hn, g.at("gru.seed1"))));
  loss.backward();
  expect_close("gru grad x", x.grad_tensor(), g.at("gru.grad_x"));
  expect_close("gru grad h0", h0.grad_tensor(), g.at("gru.grad_h0"));
  for (int i = 0; i < 4; ++i)
    expect_close(std::string("gru grad ") + keys[i], named[static_cast<size_t>(i)].second.grad_tensor(),
                 g.at(std::string("gru.grad_") + keys[i]));
}

TEST_CASE("golden: NLL (ignore_index) and cross-entropy match torch", "[golden]") {
  auto g = golden("losses");
  {
    auto targets = cfg(g, "nll")["targets"].get<std::vector<int>>();
    Tensor z = leaf(g, "nll.z");
    Tensor loss = nll_loss(log_softmax(z, -1), targets, -100);
    expect_close("nll loss", reshape(loss, {1}), g.at("nll.loss"));
    loss.backward();
    expect_close("nll grad z", z.grad_tensor(), g.at("nll.grad_z"));
  }
  {
    auto targets = cfg(g, "cross_entropy")["targets"].get<std::vector<int>>();
    Tensor z = leaf(g, "cross_entropy.z");
    Tensor loss = cross_entropy(z, targets, 2);
    expect_close("cross-entropy loss", reshape(loss, {1}), g.at("cross_entropy.loss"));
    loss.backward();
    expect_close("cross-entropy grad z", z.grad_tensor(), g.at("cross_entropy.grad_z"));
  }
}

TEST_CASE("golden: L1, MSE and the geodesic loss match torch", "[golden]") {
  auto g = golden("losses");
  struct Case { const char* name; Tensor (*fn)(const Tensor&, const Tensor&); };
  auto geo_sum = [](const Tensor& p, const Tensor& t) { return geodesic_loss(p, t, Reduction::Sum); };
  auto geo_mean = [](const Tensor& p, const Tensor& t) { return geodesic_loss(p, t, Reduction::Mean); };
  const Case cases[] = {{"l1", l1_loss}, {"mse", mse_loss}, {"geodesic_sum", +geo_sum}, {"geodesic_mean", +geo_mean}};
  for (const Case& c : cases) {
    const std::string n = c.name;
    Tensor p = leaf(g, n + ".p"), t = leaf(g, n + ".t");
    Tensor loss = c.fn(p, t);
    expect_close(n + " loss", reshape(loss, {1}), g.at(n + ".loss"));
    loss.backward();
    expect_close(n + " grad pred", p.grad_tensor(), g.at(n + ".grad_p"));
    expect_close(n + " grad target", t.grad_tensor(), g.at(n + ".grad_t"));
  }
}
