// The LSTM module: PyTorch's parameter names, shapes and order (bidirectional, stacked, peephole),
// its default init bound, the reverse direction against the forward op on the time-reversed input, the
// layer stacking against the op called by hand, and h_n / c_n carrying a sequence on exactly.
#include <catch2/catch.hpp>

#include <cmath>

#include "core/autograd.h"
#include "core/ops.h"
#include "nn/lstm.h"

using namespace choreo;
using namespace choreo::nn;

namespace {
Tensor reverse_time(const Tensor& x) {
  std::vector<Tensor> steps;
  for (index_t t = x.size(1) - 1; t >= 0; --t) steps.push_back(slice(x, 1, t, t + 1));
  return concat(steps, 1);
}
double max_abs_diff(const Tensor& a, const Tensor& b) {
  REQUIRE(a.shape() == b.shape());
  double m = 0;
  for (index_t i = 0; i < a.numel(); ++i) m = std::max(m, std::abs(double(a.data()[i]) - b.data()[i]));
  return m;
}
Tensor randn(const Shape& s, Generator& g) {
  Tensor t = Tensor::empty(s);
  fill_normal(t, 0, 1, g);
  return t;
}
}  // namespace

TEST_CASE("LSTM: PyTorch parameter names, shapes and order with peepholes and reverse directions", "[nn]") {
  Generator gen(3);
  LSTM m(LSTMOptions(5, 4).num_layers(2).bidirectional(true).peephole(true), gen);
  auto named = m.named_parameters();
  const std::vector<std::pair<std::string, Shape>> want = {
      {"weight_ih_l0", {16, 5}},          {"weight_hh_l0", {16, 4}},          {"bias_ih_l0", {16}},
      {"bias_hh_l0", {16}},               {"peephole_l0", {12}},              {"weight_ih_l0_reverse", {16, 5}},
      {"weight_hh_l0_reverse", {16, 4}},  {"bias_ih_l0_reverse", {16}},       {"bias_hh_l0_reverse", {16}},
      {"peephole_l0_reverse", {12}},      {"weight_ih_l1", {16, 8}},          {"weight_hh_l1", {16, 4}},
      {"bias_ih_l1", {16}},               {"bias_hh_l1", {16}},               {"peephole_l1", {12}},
      {"weight_ih_l1_reverse", {16, 8}},  {"weight_hh_l1_reverse", {16, 4}},  {"bias_ih_l1_reverse", {16}},
      {"bias_hh_l1_reverse", {16}},       {"peephole_l1_reverse", {12}}};
  REQUIRE(named.size() == want.size());
  for (size_t i = 0; i < want.size(); ++i) {
    CHECK(named[i].first == want[i].first);
    CHECK(named[i].second.shape() == want[i].second);
    for (index_t k = 0; k < named[i].second.numel(); ++k) REQUIRE(std::abs(named[i].second.data()[k]) <= 0.5f);
  }
  LSTM plain(LSTMOptions(5, 4), gen);
  REQUIRE(plain.named_parameters().size() == 4);
  CHECK(plain.describe() == "LSTM(5, 4, batch_first)");
  CHECK_THROWS_WITH(LSTM(LSTMOptions(5, 4).batch_first(false), gen), Catch::Contains("batch_first"));
}

TEST_CASE("LSTM: a reverse direction is the forward op on the time-reversed sequence", "[nn]") {
  Generator gen(5);
  Tensor x = randn({2, 7, 3}, gen), w_ih = randn({8, 3}, gen), w_hh = randn({8, 2}, gen), b = randn({8}, gen),
         p = randn({6}, gen), h0 = randn({2, 2}, gen), c0 = randn({2, 2}, gen);
  NoGradGuard ng;
  Tensor rev = lstm(x, h0, c0, w_ih, w_hh, b, b, p, true);
  Tensor fwd_on_reversed = reverse_time(lstm(reverse_time(x), h0, c0, w_ih, w_hh, b, b, p, false));
  CHECK(max_abs_diff(rev, fwd_on_reversed) == 0);
  // And not the same as reading forwards (the test can tell the two apart).
  CHECK(max_abs_diff(rev, lstm(x, h0, c0, w_ih, w_hh, b, b, p, false)) > 1e-3);
}

TEST_CASE("LSTM: a stacked bidirectional module is the op called layer by layer and h_n with c_n continue a sequence",
          "[nn]") {
  Generator gen(7);
  LSTM m(LSTMOptions(3, 4).num_layers(2).bidirectional(true).peephole(true), gen);
  Tensor x = randn({2, 9, 3}, gen);
  NoGradGuard ng;
  LSTMOutput r = m.forward(x, Tensor(), Tensor());
  REQUIRE(r.output.shape() == Shape({2, 9, 8}));
  REQUIRE(r.h_n.shape() == Shape({4, 2, 4}));
  REQUIRE(r.c_n.shape() == Shape({4, 2, 4}));
  auto dir = [&](const Tensor& in, int k) {
    const auto& L = m.layers[static_cast<size_t>(k)];
    return lstm(in, Tensor(), Tensor(), L.w_ih, L.w_hh, L.b_ih, L.b_hh, L.peephole, k % 2 == 1);
  };
  Tensor l0 = concat({dir(x, 0), dir(x, 1)}, 2);
  Tensor l1 = concat({dir(l0, 2), dir(l0, 3)}, 2);
  CHECK(max_abs_diff(r.output, l1) == 0);
  // h_n of the reverse direction of the last layer is its output at t = 0.
  CHECK(max_abs_diff(reshape(slice(r.h_n, 0, 3, 4), {2, 4}), reshape(slice(slice(l1, 1, 0, 1), 2, 4, 8), {2, 4})) ==
        0);

  // One forward layer: reading 9 steps = reading 5, then 4 from (h_n, c_n).
  LSTM one(LSTMOptions(3, 4).peephole(true), gen);
  LSTMOutput whole = one.forward(x, Tensor(), Tensor());
  LSTMOutput first = one.forward(slice(x, 1, 0, 5), Tensor(), Tensor());
  LSTMOutput rest = one.forward(slice(x, 1, 5, 9), first.h_n, first.c_n);
  CHECK(max_abs_diff(slice(whole.output, 1, 5, 9), rest.output) < 1e-6);
  CHECK(max_abs_diff(whole.c_n, rest.c_n) < 1e-6);
  // Starting the rest from a zero cell instead gives something else.
  LSTMOutput wrong = one.forward(slice(x, 1, 5, 9), first.h_n, Tensor::zeros({1, 2, 4}));
  CHECK(max_abs_diff(rest.output, wrong.output) > 1e-4);
}
