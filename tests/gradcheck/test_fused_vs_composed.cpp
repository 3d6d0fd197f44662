// Every fused kernel (conv1d, conv2d — also with their fused ReLU — conv_transpose2d, GRU) against the same computation composed
// from primitive ops (pad, slice, reshape, transpose, linear, add, sigmoid, tanh, mul, concat):
// values and the gradients of every input must agree (double-precision build).
#include <cmath>

#include "tests/gradcheck/gradcheck.h"

using namespace choreo;
using namespace choreo::test;

namespace {

Generator& gen() {
  static Generator g(77);
  return g;
}

// Picks indices start + i·s (i < n) of dim 1 of a 3-d tensor [A, L, B] (needs L >= start + n·s).
Tensor strided(const Tensor& a, index_t start, index_t n, index_t s) {
  const index_t A = a.size(0), B = a.size(2);
  Tensor t = slice(a, 1, start, start + n * s);
  t = reshape(t, Shape{A, n, s * B});
  return slice(t, 2, 0, B);
}

// A conv2d composed from primitives. tap(kh, kw) gives the [Co, Ci] matrix of that kernel tap.
Tensor conv_composed(const Tensor& x, const std::function<Tensor(index_t, index_t)>& tap, const Tensor& bias,
                     index_t KH, index_t KW, int sh, int sw, int ph, int pw, int dh, int dw) {
  const index_t N = x.size(0), Ci = x.size(1), H = x.size(2), W = x.size(3);
  const index_t Ho = (H + 2 * ph - dh * (KH - 1) - 1) / sh + 1, Wo = (W + 2 * pw - dw * (KW - 1) - 1) / sw + 1;
  // Pad by the conv padding plus one stride of slack so every strided slice stays in range.
  Tensor xp = pad(pad(x, 2, ph, ph + sh), 3, pw, pw + sw);
  const index_t Hp = xp.size(2), Wp = xp.size(3);
  Tensor x3 = reshape(xp, Shape{N * Ci, Hp, Wp});
  Tensor y;
  for (index_t kh = 0; kh < KH; ++kh) {
    Tensor rows = strided(x3, kh * dh, Ho, sh);  // [N·Ci, Ho, Wp]
    Tensor rows3 = reshape(rows, Shape{N * Ci * Ho, Wp, 1});
    for (index_t kw = 0; kw < KW; ++kw) {
      Tensor cols = strided(rows3, kw * dw, Wo, sw);                          // [N·Ci·Ho, Wo, 1]
      Tensor patch = transpose(reshape(cols, Shape{N, Ci, Ho * Wo}), 1, 2);  // [N, Ho·Wo, Ci]
      Tensor term = linear(patch, tap(kh, kw), Tensor());                    // [N, Ho·Wo, Co]
      y = y.defined() ? add(y, term) : term;
    }
  }
  if (bias.defined()) y = add(y, bias);
  const index_t Co = y.size(2);
  return reshape(transpose(y, 1, 2), Shape{N, Co, Ho, Wo});
}

// weight [Co, Ci, KH, KW] -> the [Co, Ci] matrix of tap (kh, kw)
Tensor conv_tap(const Tensor& w, index_t kh, index_t kw) {
  Tensor t = slice(slice(w, 2, kh, kh + 1), 3, kw, kw + 1);
  return reshape(t, Shape{w.size(0), w.size(1)});
}

// Inserts s − 1 zeros between neighbours along H and W: [N, C, H, W] -> [N, C, (H−1)s+1, (W−1)s+1].
Tensor dilate(const Tensor& x, index_t s) {
  const index_t N = x.size(0), C = x.size(1), H = x.size(2), W = x.size(3);
  const index_t Hd = (H - 1) * s + 1, Wd = (W - 1) * s + 1;
  Tensor t = pad(reshape(x, Shape{N * C * H, W, 1}), 2, 0, s - 1);  // [NCH, W, s]
  t = slice(reshape(t, Shape{N * C * H, W * s}), 1, 0, Wd);
  t = pad(reshape(t, Shape{N * C, H, 1, Wd}), 2, 0, s - 1);  // [NC, H, s, Wd]
  t = slice(reshape(t, Shape{N * C, H * s, Wd}), 1, 0, Hd);
  return reshape(t, Shape{N, C, Hd, Wd});
}

double max_abs_diff(const Tensor& a, const Tensor& b) {
  REQUIRE(a.shape() == b.shape());
  double m = 0;
  for (index_t i = 0; i < a.numel(); ++i) m = std::max(m, std::abs(double(a.data()[i]) - b.data()[i]));
  return m;
}
double max_abs(const Tensor& a) {
  double m = 0;
  for (index_t i = 0; i < a.numel(); ++i) m = std::max(m, std::abs(double(a.data()[i])));
  return m;
}

// Runs fused and composed on fresh copies of the same inputs with the same upstream gradient and
// compares the outputs and every input's gradient.
void compare(const std::string& name, const OpFn& fused, const OpFn& composed, const std::vector<Tensor>& inputs) {
  auto run = [&](const OpFn& f, std::vector<Tensor>& grads) {
    std::vector<Tensor> xs;
    for (const Tensor& x : inputs) {
      Tensor c = x.detach();
      c.set_requires_grad(true);
      xs.push_back(c);
    }
    Tensor out = f(xs);
    Generator g(5);
    out.backward(randn(out.shape(), g));
    for (Tensor& x : xs) grads.push_back(x.grad_tensor());
    return out.detach();
  };
  std::vector<Tensor> gf, gc;
  Tensor yf = run(fused, gf), yc = run(composed, gc);
  INFO(name << " output " << yf.shape().str());
  CHECK(max_abs(yf) > 0);
  CHECK(max_abs_diff(yf, yc) <= 1e-10 * (1 + max_abs(yf)));
  for (size_t k = 0; k < inputs.size(); ++k) {
    INFO(name << " gradient of input " << k << " " << inputs[k].shape().str());
    CHECK(max_abs(gf[k]) > 0);
    CHECK(max_abs_diff(gf[k], gc[k]) <= 1e-10 * (1 + max_abs(gf[k])));
  }
}

using V = const std::vector<Tensor>&;

}  // namespace

TEST_CASE("fused vs composed conv2d", "[fused]") {
  for (int stride : {1, 2})
    for (int padding : {0, 1})
      for (bool with_relu : {false, true}) {  // with_relu: the fused ReLU against relu(composed)
        auto fused = [=](V x) { return conv2d(x[0], x[1], x[2], {stride, padding, with_relu}); };
        auto composed = [=](V x) {
          Tensor y = conv_composed(x[0], [&](index_t kh, index_t kw) { return conv_tap(x[1], kh, kw); }, x[2], 3, 2,
                                   stride, stride, padding, padding, 1, 1);
          return with_relu ? relu(y) : y;
        };
        compare("conv2d s" + std::to_string(stride) + " p" + std::to_string(padding) + (with_relu ? " relu" : ""),
                fused, composed, {randn({2, 3, 7, 6}, gen()), randn({4, 3, 3, 2}, gen()), randn({4}, gen())});
      }
}

TEST_CASE("fused vs composed conv1d", "[fused]") {
  struct Case { int stride, padding, dilation; };
  for (Case c : {Case{1, 0, 1}, Case{2, 1, 1}, Case{1, 2, 2}, Case{3, 2, 2}})
  for (bool with_relu : {false, true}) {  // with_relu: the fused ReLU against relu(composed)
    auto fused = [=](V x) { return conv1d(x[0], x[1], x[2], {c.stride, c.padding, c.dilation, with_relu}); };
    auto composed = [=](V x) {
      const index_t N = x[0].size(0), Ci = x[0].size(1), L = x[0].size(2), Co = x[1].size(0), K = x[1].size(2);
      Tensor x4 = reshape(x[0], Shape{N, Ci, 1, L});
      auto tap = [&](index_t, index_t k) { return reshape(slice(x[1], 2, k, k + 1), Shape{Co, Ci}); };
      Tensor y = conv_composed(x4, tap, x[2], 1, K, 1, c.stride, 0, c.padding, 1, c.dilation);
      y = reshape(y, Shape{N, Co, y.size(3)});
      return with_relu ? relu(y) : y;
    };
    compare("conv1d s" + std::to_string(c.stride) + " p" + std::to_string(c.padding) + " d" +
                std::to_string(c.dilation) + (with_relu ? " relu" : ""),
            fused, composed, {randn({2, 3, 11}, gen()), randn({4, 3, 3}, gen()), randn({4}, gen())});
  }
}

TEST_CASE("fused vs composed conv_transpose2d", "[fused]") {
  struct Case { index_t k; int stride, padding; };
  for (Case c : {Case{2, 2, 0}, Case{3, 2, 1}, Case{3, 1, 1}, Case{4, 2, 1}}) {
    auto fused = [=](V x) { return conv_transpose2d(x[0], x[1], x[2], {c.stride, c.padding}); };
    // The adjoint of a conv: zero-insert the input by the stride, pad by k−1−p, then a stride-1
    // conv with the kernel flipped and its channel roles swapped.
    auto composed = [=](V x) {
      Tensor xd = dilate(x[0], c.stride);
      auto tap = [&](index_t kh, index_t kw) {
        Tensor t = slice(slice(x[1], 2, c.k - 1 - kh, c.k - kh), 3, c.k - 1 - kw, c.k - kw);  // [Ci, Co, 1, 1]
        return transpose(reshape(t, Shape{x[1].size(0), x[1].size(1)}), 0, 1);             // [Co, Ci]
      };
      const int q = static_cast<int>(c.k) - 1 - c.padding;
      return conv_composed(xd, tap, x[2], c.k, c.k, 1, 1, q, q, 1, 1);
    };
    compare("conv_transpose2d k" + std::to_string(c.k) + " s" + std::to_string(c.stride) + " p" +
                std::to_string(c.padding),
            fused, composed, {randn({2, 3, 4, 3}, gen()), randn({3, 2, c.k, c.k}, gen()), randn({2}, gen())});
  }
}

TEST_CASE("fused vs composed gru", "[fused]") {
  const index_t N = 3, T = 5, I = 4, Hd = 3;
  auto fused = [](V x) { return gru(x[0], x[1], x[2], x[3], x[4], x[5]); };
  // PyTorch's equations one step at a time.
  auto composed = [=](V x) {
    Tensor h = x[1];
    std::vector<Tensor> steps;
    for (index_t t = 0; t < T; ++t) {
      Tensor xt = reshape(slice(x[0], 1, t, t + 1), Shape{N, I});
      Tensor gi = linear(xt, x[2], x[4]), gh = linear(h, x[3], x[5]);
      Tensor r = sigmoid(add(slice(gi, 1, 0, Hd), slice(gh, 1, 0, Hd)));
      Tensor z = sigmoid(add(slice(gi, 1, Hd, 2 * Hd), slice(gh, 1, Hd, 2 * Hd)));
      Tensor n = choreo::tanh(add(slice(gi, 1, 2 * Hd, 3 * Hd), mul(r, slice(gh, 1, 2 * Hd, 3 * Hd))));
      h = add(mul(add_scalar(neg(z), 1), n), mul(z, h));
      steps.push_back(reshape(h, Shape{N, 1, Hd}));
    }
    return concat(steps, 1);
  };
  compare("gru", fused, composed,
          {randn({N, T, I}, gen()), randn({N, Hd}, gen(), 0.5), randn({3 * Hd, I}, gen(), 0.6),
           randn({3 * Hd, Hd}, gen(), 0.6), randn({3 * Hd}, gen(), 0.5), randn({3 * Hd}, gen(), 0.5)});
}
