// Op semantics in the float build: values against independent loops, shape errors naming both
// shapes, no_grad, the graph's life cycle, masking, dropout statistics and the loss conventions.
#include <catch2/catch.hpp>

#include <cmath>
#include <memory>
#include <string>

#include "core/autograd.h"
#include "core/ops.h"
#include "tests/core/test_ops_util.h"

using namespace choreo;
using namespace choreo::test;

namespace {
Generator& gen() {
  static Generator g(11);
  return g;
}

// The message of the std::invalid_argument that f throws ("" if it throws nothing).
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}
bool has(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }
}  // namespace

TEST_CASE("ops: shape errors name the op and both shapes", "[ops]") {
  Tensor a = Tensor::zeros({2, 3}), b = Tensor::zeros({4}), w = Tensor::zeros({5, 7});
  std::string m = error_of([&] { add(a, b); });
  CHECK(has(m, "add"));
  CHECK(has(m, "[2, 3]"));
  CHECK(has(m, "[4]"));
  m = error_of([&] { linear(a, w, Tensor()); });
  CHECK(has(m, "linear"));
  CHECK(has(m, "[2, 3]"));
  CHECK(has(m, "[5, 7]"));
  m = error_of([&] { matmul(a, w); });
  CHECK(has(m, "matmul"));
  CHECK(has(m, "[5, 7]"));
  m = error_of([&] { mse_loss(a, Tensor::zeros({3, 2})); });
  CHECK(has(m, "mse_loss"));
  CHECK(has(m, "[3, 2]"));
  m = error_of([&] { conv2d(Tensor::zeros({1, 3, 8, 8}), Tensor::zeros({4, 2, 3, 3}), Tensor()); });
  CHECK(has(m, "conv2d"));
  CHECK(has(m, "[1, 3, 8, 8]"));
  CHECK(has(m, "[4, 2, 3, 3]"));
  m = error_of([&] { conv1d(Tensor::zeros({1, 3, 2}), Tensor::zeros({4, 3, 5}), Tensor()); });
  CHECK(has(m, "too small"));
  m = error_of([&] { concat({a, Tensor::zeros({3, 3})}, 1); });
  CHECK(has(m, "[2, 3]"));
  CHECK(has(m, "[3, 3]"));
  m = error_of([&] { gru(Tensor::zeros({2, 3, 4}), Tensor(), Tensor::zeros({6, 4}), Tensor::zeros({6, 3}), Tensor(), Tensor()); });
  CHECK(has(m, "w_hh"));
  CHECK(has(m, "[6, 3]"));
  CHECK(has(m, "[6, 2]"));
  m = error_of([&] { geodesic_loss(Tensor::zeros({2, 3}), Tensor::zeros({2, 3})); });
  CHECK(has(m, "last dim of 4"));
  CHECK(has(error_of([&] { reshape(a, Shape{7}); }), "[7]"));
  CHECK(has(error_of([&] { slice(a, 1, 2, 5); }), "out of bounds"));
  CHECK(has(error_of([&] { nll_loss(a, {0, 9}); }), "out of range"));
  CHECK(has(error_of([&] { embedding(w, {5}, Shape{1}); }), "out of range"));
}

TEST_CASE("ops: broadcasting add/mul/div match explicit loops", "[ops]") {
  Tensor a = randn_t({2, 3, 4}, gen()), b = randn_t({3, 1}, gen());
  Tensor s = add(a, b), p = mul(a, b), q = div(a, b);
  REQUIRE(s.shape() == a.shape());
  for (index_t i = 0; i < 2; ++i)
    for (index_t j = 0; j < 3; ++j)
      for (index_t k = 0; k < 4; ++k) {
        const real x = a.data()[(i * 3 + j) * 4 + k], y = b.data()[j];
        CHECK(s.data()[(i * 3 + j) * 4 + k] == x + y);
        CHECK(p.data()[(i * 3 + j) * 4 + k] == x * y);
        CHECK(q.data()[(i * 3 + j) * 4 + k] == x / y);
      }
}

TEST_CASE("ops: no_grad records nothing, the graph is freed after backward", "[ops][autograd]") {
  Tensor x = randn_t({2, 3, 8, 8}, gen(), 1, true), w = randn_t({4, 3, 3, 3}, gen(), 1, true);
  const long before = live_nodes();
  {
    NoGradGuard ng;
    Tensor y = sum(relu(conv2d(x, w, Tensor(), {1, 1})));
    CHECK(y.is_leaf());
    CHECK(!y.requires_grad());
    CHECK(live_nodes() == before);
  }
  Tensor y = sum(relu(conv2d(x, w, Tensor(), {1, 1})));
  CHECK(live_nodes() == before + 3);
  y.backward();
  CHECK(live_nodes() == before);
  CHECK(x.has_grad());
  CHECK(w.has_grad());
  // Inputs that do not require grad are never recorded.
  Tensor c = Tensor::full({3}, 2);
  CHECK(mul(c, c).is_leaf());
}

TEST_CASE("ops: gradients accumulate across two backward passes", "[ops][autograd]") {
  Tensor x = randn_t({5}, gen(), 1, true);
  sum(square(x)).backward();
  sum(square(x)).backward();
  for (index_t i = 0; i < 5; ++i) CHECK(x.grad()[i] == Approx(4 * x.data()[i]));
}

TEST_CASE("ops: a tensor feeding several rules gets the sum, whichever rule writes its gradient first", "[ops][autograd]") {
  // The first rule to reach a gradient buffer writes it (grad_slot's `fresh`) and later ones add;
  // reshape hands its buffer over when it can. Every order of arrival must give the same sum.
  Tensor x = randn_t({2, 3, 20}, gen(), 1, true), w = randn_t({4, 3, 3}, gen(), 1, true);
  Conv1dArgs a;
  a.padding = 1;
  Tensor u = Tensor::from({2, 3, 20}, randn_vec(120, gen()));
  // y = <u, relu(x)> + sum(exp(x)) + sum(conv1d(x, w)) + <u, reshape(x)>
  Tensor y = add(add(sum(mul(relu(x), u)), sum(exp(x))),
                 add(sum(conv1d(x, w, Tensor(), a)), sum(mul(reshape(reshape(x, {6, 20}), {2, 3, 20}), u))));
  y.backward();
  std::vector<real> wsum(3 * 3, 0);  // d sum(conv1d)/dx[n, ci, l] = sum over co and the taps that reach l
  for (index_t co = 0; co < 4; ++co)
    for (index_t k = 0; k < 9; ++k) wsum[static_cast<size_t>(k)] += w.data()[co * 9 + k];
  for (index_t n = 0; n < 2; ++n)
    for (index_t ci = 0; ci < 3; ++ci)
      for (index_t l = 0; l < 20; ++l) {
        const index_t i = (n * 3 + ci) * 20 + l;
        const real xv = x.data()[i], uv = u.data()[i];
        double want = (xv > 0 ? uv : 0) + std::exp(xv) + uv;
        for (index_t k = 0; k < 3; ++k) {
          const index_t o = l + 1 - k;  // output position fed by x[l] through tap k
          if (o >= 0 && o < 20) want += wsum[static_cast<size_t>(ci * 3 + k)];
        }
        INFO("x[" << n << ", " << ci << ", " << l << "]");
        CHECK(x.grad()[i] == Approx(want).epsilon(1e-5).margin(1e-5));  // terms of order 1 may cancel
      }
}

TEST_CASE("ops: reshape at the root keeps the root's gradient (nothing is handed over)", "[ops][autograd]") {
  Tensor x = randn_t({2, 3}, gen(), 1, true);
  Tensor r = reshape(x, {6});
  Tensor seed = Tensor::from({6}, {1, 2, 3, 4, 5, 6});
  r.backward(seed);
  for (index_t i = 0; i < 6; ++i) {
    CHECK(x.grad()[i] == seed.data()[i]);
    CHECK(r.grad()[i] == seed.data()[i]);
  }
}

TEST_CASE("ops: a fused conv + relu at the root leaves its seed gradient as it was", "[ops][autograd]") {
  // Inside a walk the rule masks out.grad in place (it is dropped afterwards); at the root it is
  // the caller's seed and must survive.
  Tensor x = randn_t({2, 3, 40}, gen(), 1, true), w = randn_t({4, 3, 5}, gen(), 1, true);
  Tensor y = conv1d(x, w, Tensor(), Conv1dArgs{2, 2, 1, true});
  const std::vector<real> seed = randn_vec(y.numel(), gen());
  y.backward(Tensor::from(y.shape(), seed));
  index_t clipped = 0;
  for (index_t i = 0; i < y.numel(); ++i) {
    clipped += y.data()[i] == 0;
    CHECK(y.grad()[i] == seed[static_cast<size_t>(i)]);
  }
  CHECK(clipped > 0);
}

TEST_CASE("ops: conv with a fused relu equals relu(conv) in value and every gradient", "[ops][autograd]") {
  // Direct kernels (stride 1), the polyphase split (stride 2) and im2col (dilation 2, 2-d stride 2).
  struct Case { Shape x, w; int stride, pad, dil; };
  for (const Case c : {Case{{3, 8, 40}, {6, 8, 5}, 1, 2, 1}, Case{{3, 8, 41}, {6, 8, 5}, 2, 2, 1},
                       Case{{3, 8, 40}, {6, 8, 3}, 1, 2, 2}, Case{{2, 4, 20, 18}, {5, 4, 3, 3}, 1, 1, 1},
                       Case{{2, 4, 20, 18}, {5, 4, 3, 3}, 2, 1, 1}}) {
    INFO("x " << c.x.str() << " w " << c.w.str() << " stride " << c.stride << " dilation " << c.dil);
    const bool one_d = c.x.ndim == 3;
    Tensor x = randn_t(c.x, gen(), 1, true), w = randn_t(c.w, gen(), 0.3f, true), b = randn_t({c.w[0]}, gen(), 1, true);
    const auto conv = [&](bool fused) {
      if (one_d) return conv1d(x, w, b, Conv1dArgs{c.stride, c.pad, c.dil, fused});
      return conv2d(x, w, b, Conv2dArgs{c.stride, c.pad, fused});
    };
    std::vector<std::vector<real>> got[2];
    std::vector<real> values[2];
    for (int fused = 0; fused < 2; ++fused) {
      for (Tensor* t : {&x, &w, &b}) t->zero_grad();
      Tensor y = fused ? conv(true) : relu(conv(false));
      values[fused] = y.to_vector();
      Tensor u = Tensor::from(y.shape(), randn_vec(y.numel(), *std::make_unique<Generator>(5)));
      sum(mul(y, u)).backward();
      for (Tensor* t : {&x, &w, &b}) got[fused].push_back(t->grad_tensor().to_vector());
    }
    index_t zeros = 0;
    for (real v : values[1]) zeros += v == 0;
    REQUIRE(zeros > 0);  // some outputs were clipped, so the mask matters
    CHECK(values[1] == values[0]);  // bit for bit: the same sums, clipped in a register or afterwards
    for (int k = 0; k < 3; ++k) CHECK(rel_err(got[1][static_cast<size_t>(k)], got[0][static_cast<size_t>(k)]) < 1e-6);
  }
}

TEST_CASE("ops: softmax rows sum to one and cross_entropy is -log p of the target", "[ops]") {
  Tensor z = randn_t({4, 6}, gen(), 3);
  Tensor p = softmax(z, -1);
  for (index_t r = 0; r < 4; ++r) {
    double s = 0;
    for (index_t c = 0; c < 6; ++c) s += p.data()[r * 6 + c];
    CHECK(s == Approx(1).epsilon(1e-6));
  }
  const std::vector<int> t{5, -100, 0, 2};
  double expect = 0;
  for (index_t r : {0, 2, 3}) {
    double lse = 0;
    for (index_t c = 0; c < 6; ++c) lse += std::exp(double(z.data()[r * 6 + c]));
    expect += std::log(lse) - z.data()[r * 6 + t[static_cast<size_t>(r)]];
  }
  CHECK(cross_entropy(z, t).item() == Approx(expect / 3).epsilon(1e-5));
}

TEST_CASE("ops: nll_loss with every row masked is 0 with a zero gradient", "[ops]") {
  Tensor lp = randn_t({3, 4}, gen(), 1, true);
  Tensor l = nll_loss(lp, {-100, -100, -100});
  CHECK(l.item() == 0);
  l.backward();
  for (index_t i = 0; i < 12; ++i) CHECK(lp.grad()[i] == 0);
}

TEST_CASE("ops: l1 gradient is 0 where pred equals target, relu and abs are 0 at 0", "[ops]") {
  Tensor p = Tensor::from({3}, {1, 2, 3}, true), t = Tensor::from({3}, {1, 0, 5});
  l1_loss(p, t).backward();
  CHECK(p.grad()[0] == 0);
  CHECK(p.grad()[1] == Approx(1.0 / 3));
  CHECK(p.grad()[2] == Approx(-1.0 / 3));
  Tensor z = Tensor::from({1}, {0}, true);
  add(relu(z), choreo::abs(z)).backward(Tensor::from({1}, {1}));
  CHECK(z.grad()[0] == 0);
}

TEST_CASE("ops: max_pool2d sends a tie's gradient to the first maximum only", "[ops]") {
  Tensor x = Tensor::from({1, 1, 2, 2}, {3, 3, 1, 3}, true);
  Tensor y = max_pool2d(x, 2);
  CHECK(y.item() == 3);
  y.backward();
  CHECK(x.grad()[0] == 1);
  CHECK(x.grad()[1] == 0);
  CHECK(x.grad()[3] == 0);
}

TEST_CASE("ops: dropout keeps about 1-p, scales survivors, and its mask depends only on (seed, i)", "[ops]") {
  const real p = 0.3f;
  Tensor x = Tensor::full({100000}, 1);
  Generator g1(5);
  Tensor y = dropout(x, p, g1, true);
  index_t kept = 0;
  for (index_t i = 0; i < y.numel(); ++i) {
    const real v = y.data()[i];
    CHECK((v == 0 || v == Approx(1 / (1 - p))));
    kept += v != 0;
  }
  CHECK(double(kept) / y.numel() == Approx(1 - p).margin(0.01));
  // A shorter tensor from the same generator state sees the same mask prefix.
  Generator g2(5);
  Tensor y2 = dropout(Tensor::full({1000}, 1), p, g2, true);
  for (index_t i = 0; i < 1000; ++i) CHECK(y2.data()[i] == y.data()[i]);
  // Consecutive calls draw fresh masks; eval mode is the identity.
  Tensor y3 = dropout(Tensor::full({1000}, 1), p, g2, true);
  CHECK(y3.to_vector() != y2.to_vector());
  Tensor e = dropout(x, p, g2, false);
  CHECK(e.to_vector() == x.to_vector());
}

TEST_CASE("ops: geodesic loss gives the rotation angle and folds q and -q", "[ops]") {
  const double ang = 0.7;
  // target = rotation by `ang` about x; pred = identity scaled by 3 (normalised inside).
  Tensor t = Tensor::from({2, 4}, {real(std::cos(ang / 2)), real(std::sin(ang / 2)), 0, 0,  //
                                   real(-std::cos(ang / 2)), real(-std::sin(ang / 2)), 0, 0});
  Tensor pr = Tensor::from({2, 4}, {3, 0, 0, 0, 3, 0, 0, 0});
  CHECK(geodesic_loss(pr, t, Reduction::Mean).item() == Approx(ang).epsilon(1e-5));
  CHECK(geodesic_loss(t, t).item() == Approx(0).margin(1e-6));
  Tensor neg_t = neg(t);
  CHECK(geodesic_loss(neg_t, t).item() == Approx(0).margin(1e-6));
}

TEST_CASE("ops: transpose, concat, slice and pad move elements where they belong", "[ops]") {
  Tensor a = randn_t({2, 3, 4}, gen());
  Tensor t = transpose(a, 0, 2);
  REQUIRE(t.shape() == Shape({4, 3, 2}));
  for (index_t i = 0; i < 2; ++i)
    for (index_t j = 0; j < 3; ++j)
      for (index_t k = 0; k < 4; ++k) CHECK(t.data()[(k * 3 + j) * 2 + i] == a.data()[(i * 3 + j) * 4 + k]);
  Tensor c = concat({slice(a, 1, 0, 1), slice(a, 1, 1, 3)}, 1);
  CHECK(c.to_vector() == a.to_vector());
  Tensor pd = pad(a, 2, 1, 2, 9);
  REQUIRE(pd.shape() == Shape({2, 3, 7}));
  CHECK(pd.data()[0] == 9);
  CHECK(pd.data()[1] == a.data()[0]);
  CHECK(pd.data()[6] == 9);
  CHECK(slice(pd, 2, 1, 5).to_vector() == a.to_vector());
}

TEST_CASE("ops: engine.md worked example y = sum(relu(W x + b))", "[ops][autograd]") {
  // The numbers are derived by hand in docs/engine.md.
  Tensor x = Tensor::from({1, 2}, {3, 1}, true);
  Tensor W = Tensor::from({2, 2}, {1, -2, 0.5f, 1}, true);
  Tensor b = Tensor::from({2}, {0.5f, -4}, true);
  const long before = live_nodes();
  Tensor z = linear(x, W, b);
  CHECK(z.to_vector() == std::vector<real>{1.5f, -1.5f});
  Tensor y = sum(relu(z));
  CHECK(live_nodes() == before + 3);
  CHECK(y.item() == 1.5f);
  y.backward();
  CHECK(live_nodes() == before);
  CHECK(W.grad_tensor().to_vector() == std::vector<real>{3, 1, 0, 0});
  CHECK(b.grad_tensor().to_vector() == std::vector<real>{1, 0});
  CHECK(x.grad_tensor().to_vector() == std::vector<real>{1, -2});
}
