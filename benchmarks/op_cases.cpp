// The table of op cases: every op of core/ops.h, each row one op at one set of shapes, and the modes
// that run it (op_cases.h lists them and what each compares).
//
// How to add an op: add a row in its section below — a unique name, its modes, its inputs (a shape
// and how the values are drawn: normal, uniform, away_from_zero near a kink at 0, distinct for
// max-like ops, or a fill of its own) and the op through core/ops.h. kGradcheck gives it a
// finite-difference check; a second row at a size where its parallel paths run, with kDeterminism,
// a 1-vs-2-thread check. A fused op also sets `composed`, the same computation from primitive ops
// (kComposed). A heavy op with a raw kernel pair in core/kernels.h sets `kernels` (op_case_paths.h
// pairs its fast kernel with the plain reference) for kKernel, and a kBench row at the size
// `choreo bench` validates it at. Tolerances are Tolerance's unless the row says otherwise, and why.
#include "benchmarks/op_cases.h"

#include <cmath>
#include <set>
#include <stdexcept>

#include "benchmarks/op_case_paths.h"
#include "core/ops.h"

namespace choreo::opcases {

// ---- how inputs are drawn --------------------------------------------------------------------------------
namespace {
Input with_fill(const Shape& s, std::function<void(Tensor&, Generator&)> fill) {
  Input in;
  in.shape = s, in.fill = std::move(fill);
  return in;
}
}  // namespace

Input normal(const Shape& s, double scale) {
  return with_fill(s, [scale](Tensor& t, Generator& g) { fill_normal(t, 0, static_cast<real>(scale), g); });
}
Input uniform(const Shape& s, double lo, double hi) {
  return with_fill(
      s, [lo, hi](Tensor& t, Generator& g) { fill_uniform(t, static_cast<real>(lo), static_cast<real>(hi), g); });
}
Input away_from_zero(const Shape& s, double margin, double scale) {
  return with_fill(s, [margin, scale](Tensor& t, Generator& g) {
    fill_normal(t, 0, static_cast<real>(scale), g);
    for (index_t i = 0; i < t.numel(); ++i) {
      real& v = t.data()[i];
      v += static_cast<real>(v >= 0 ? margin : -margin);
    }
  });
}
Input distinct(const Shape& s) {
  return with_fill(s, [](Tensor& t, Generator& g) {
    const std::vector<int> perm = randperm(static_cast<int>(t.numel()), g);
    for (index_t i = 0; i < t.numel(); ++i) t.data()[i] = real(0.1) * perm[static_cast<size_t>(i)] - 1;
  });
}
Input unit_quaternions(const Shape& s) {
  return with_fill(s, [](Tensor& t, Generator& g) {
    fill_normal(t, 0, 1, g);
    for (real* q = t.data(); q < t.data() + t.numel(); q += 4) {
      const real n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
      for (int j = 0; j < 4; ++j) q[j] /= n;
    }
  });
}

void rotation_pairs(Tensor& pred, Tensor& target, double angle, Generator& gen) {
  unit_quaternions(target.shape()).fill(target, gen);
  for (index_t q = 0; q < target.numel() / 4; ++q) {
    const real* t = target.data() + 4 * q;
    const double ax[3] = {gen.normal(), gen.normal(), gen.normal()};
    const double an = std::sqrt(ax[0] * ax[0] + ax[1] * ax[1] + ax[2] * ax[2]), s = std::sin(angle / 2) / an;
    const double d[4] = {std::cos(angle / 2), s * ax[0], s * ax[1], s * ax[2]};
    const double scale = (0.5 + gen.uniform()) * (q % 2 ? -1 : 1);
    const double p[4] = {t[0] * d[0] - t[1] * d[1] - t[2] * d[2] - t[3] * d[3],  // t ⊗ d
                         t[0] * d[1] + t[1] * d[0] + t[2] * d[3] - t[3] * d[2],
                         t[0] * d[2] - t[1] * d[3] + t[2] * d[0] + t[3] * d[1],
                         t[0] * d[3] + t[1] * d[2] - t[2] * d[1] + t[3] * d[0]};
    for (int j = 0; j < 4; ++j) pred.data()[4 * q + j] = static_cast<real>(scale * p[j]);
  }
}

namespace {

using V = const std::vector<Tensor>&;
constexpr unsigned G = kGradcheck, C = kComposed, K = kKernel, D = kDeterminism, B = kBench;

struct Table {
  std::vector<OpCase> rows;
  OpCase& add(std::string name, unsigned modes, std::vector<Input> inputs, OpFn op = nullptr) {
    OpCase r;
    r.name = std::move(name), r.modes = modes, r.inputs = std::move(inputs), r.op = std::move(op);
    rows.push_back(std::move(r));
    return rows.back();
  }
};

Input named(Input in, const char* name) {
  in.name = name;
  return in;
}

// ---- elementwise, linear algebra, reductions, shapes -------------------------------------------------------
void elementwise_rows(Table& t) {
  t.add("add same shape", G, {normal({3, 4}), normal({3, 4})}, [](V x) { return add(x[0], x[1]); });
  t.add("add broadcast", G, {normal({2, 3, 4}), normal({3, 1})}, [](V x) { return add(x[0], x[1]); });
  t.add("add broadcast to more dims", G, {normal({4}), normal({2, 3, 1})}, [](V x) { return add(x[0], x[1]); });
  t.add("sub broadcast", G, {normal({2, 1, 4}), normal({3, 4})}, [](V x) { return sub(x[0], x[1]); });
  t.add("mul broadcast", G, {normal({2, 3, 4}), normal({1, 3, 1})}, [](V x) { return mul(x[0], x[1]); });
  t.add("mul self", G, {normal({5})}, [](V x) { return mul(x[0], x[0]); });
  t.add("div broadcast", G, {normal({2, 3, 4}), away_from_zero({4}, 0.7, 0.3)}, [](V x) { return div(x[0], x[1]); });
  t.add("add_scalar", G, {normal({3, 2})}, [](V x) { return add_scalar(x[0], real(2.5)); });
  t.add("mul_scalar", G, {normal({3, 2})}, [](V x) { return mul_scalar(x[0], real(-1.75)); });
  t.add("neg", G, {normal({3, 2})}, [](V x) { return neg(x[0]); });
  t.add("relu", G, {away_from_zero({4, 5}, 0.05)}, [](V x) { return relu(x[0]); });
  t.add("sigmoid", G, {normal({4, 5}, 3)}, [](V x) { return sigmoid(x[0]); });
  t.add("tanh", G, {normal({4, 5}, 2)}, [](V x) { return choreo::tanh(x[0]); });
  t.add("exp", G, {normal({4, 5})}, [](V x) { return choreo::exp(x[0]); });
  t.add("log", G, {uniform({4, 5}, 0.2, 3)}, [](V x) { return choreo::log(x[0]); });
  t.add("sqrt", G, {uniform({4, 5}, 0.2, 3)}, [](V x) { return choreo::sqrt(x[0]); });
  t.add("square", G, {normal({4, 5})}, [](V x) { return square(x[0]); });
  t.add("abs", G, {away_from_zero({4, 5}, 0.05)}, [](V x) { return choreo::abs(x[0]); });
  t.add("mul then tanh 300x400", D, {normal({300, 400}), normal({300, 400})},
        [](V x) { return choreo::tanh(mul(x[0], x[1])); });
  // A fresh generator with the same seed inside the op: every evaluation draws the same mask.
  t.add("dropout fixed mask", G, {normal({6, 7})}, [](V x) {
    Generator g(99);
    return dropout(x[0], real(0.4), g, true);
  });
  t.add("dropout 300x400", D, {normal({300, 400})}, [](V x) {
    Generator g(3);
    return dropout(x[0], real(0.3), g, true);
  });
}

void linalg_rows(Table& t) {
  auto matmul_op = [](V x) { return matmul(x[0], x[1]); };
  auto linear_op = [](V x) { return linear(x[0], x[1], x.size() > 2 ? x[2] : Tensor()); };
  t.add("matmul", G, {normal({3, 4}), normal({4, 5})}, matmul_op);
  t.add("matmul batched", G, {normal({2, 3, 4}), normal({2, 4, 2})}, matmul_op);
  t.add("matmul batched 3x40x30x50", K, {named(normal({3, 40, 30}), "a"), named(normal({3, 30, 50}), "b")}, matmul_op)
      .kernels = matmul_kernels();
  t.add("matmul batched 4x60x70x80", D, {normal({4, 60, 70}), normal({4, 70, 80})}, matmul_op);
  t.add("linear", G, {normal({2, 3, 5}), normal({4, 5}), normal({4})}, linear_op);
  t.add("linear no bias", G, {normal({3, 5}), normal({2, 5})}, linear_op);
  t.add("linear 130x70 to 50", K,
        {named(normal({130, 70}), "x"), named(normal({50, 70}), "weight"), named(normal({50}), "bias")}, linear_op)
      .kernels = linear_kernels();
  t.add("linear 700x90 to 2100", D, {normal({700, 90}), normal({2100, 90}), normal({2100})}, linear_op);
}

void reduction_rows(Table& t) {
  t.add("sum all", G, {normal({3, 4, 2})}, [](V x) { return sum(x[0]); });
  for (int d : {0, 1, -1})
    for (bool keep : {false, true})
      t.add("sum dim " + std::to_string(d) + (keep ? " keepdim" : ""), G, {normal({3, 4, 2})},
            [d, keep](V x) { return sum(x[0], d, keep); });
  t.add("sum 300x500", D, {normal({300, 500})}, [](V x) { return sum(x[0]); });
  t.add("mean all", G, {normal({3, 4, 2})}, [](V x) { return mean(x[0]); });
  for (int d : {0, 1, 2})
    t.add("mean dim " + std::to_string(d) + (d == 1 ? " keepdim" : ""), G, {normal({3, 4, 2})},
          [d](V x) { return mean(x[0], d, d == 1); });
  t.add("mean dim 1 300x50x20", D, {normal({300, 50, 20})}, [](V x) { return mean(x[0], 1); });
  t.add("softmax last dim", G, {normal({3, 5}, 2)}, [](V x) { return softmax(x[0], -1); });
  t.add("softmax dim 0", G, {normal({3, 2, 4}, 2)}, [](V x) { return softmax(x[0], 0); });
  t.add("log_softmax last dim", G, {normal({3, 5}, 2)}, [](V x) { return log_softmax(x[0], -1); });
  t.add("log_softmax dim 1", G, {normal({2, 3, 4}, 2)}, [](V x) { return log_softmax(x[0], 1); });
  t.add("log_softmax 400x200", D, {normal({400, 200})}, [](V x) { return log_softmax(x[0], -1); });
}

void shape_rows(Table& t) {
  // Index 2 appears twice: its row must receive both gradients.
  t.add("embedding", G, {normal({5, 3})}, [](V x) { return embedding(x[0], {2, 0, 2, 4, 1, 3}, Shape{2, 3}); });
  t.add("concat dim 1", G, {normal({2, 3, 2}), normal({2, 1, 2}), normal({2, 2, 2})}, [](V x) {
    return concat({x[0], x[1], x[2]}, 1);
  });
  t.add("concat dim 0", G, {normal({1, 3}), normal({2, 3})}, [](V x) { return concat({x[0], x[1]}, 0); });
  t.add("slice", G, {normal({2, 4, 3})}, [](V x) { return slice(x[0], 1, 1, 3); });
  t.add("slice last dim", G, {normal({2, 4, 3})}, [](V x) { return slice(x[0], -1, 0, 2); });
  t.add("pad", G, {normal({2, 3, 2})}, [](V x) { return pad(x[0], 2, 1, 2, real(0.5)); });
  t.add("reshape", G, {normal({2, 3, 4})}, [](V x) { return reshape(x[0], Shape{4, 6}); });
  t.add("transpose 0 2", G, {normal({2, 3, 4})}, [](V x) { return transpose(x[0], 0, 2); });
  t.add("transpose 1 3", G, {normal({2, 3, 2, 4})}, [](V x) { return transpose(x[0], 1, 3); });
}

// ---- convolutions ---------------------------------------------------------------------------------------------
// x, weight (at PyTorch's fan-in scale 1/√(numel/rows), so outputs stay O(1) at any size) and, given
// its shape, a bias.
std::vector<Input> conv_inputs(const Shape& x, const Shape& w, const Shape& bias = Shape{}) {
  std::vector<Input> in{named(normal(x), "x"), named(normal(w, 1 / std::sqrt(double(w.numel() / w[0]))), "weight")};
  if (bias.ndim > 0) in.push_back(named(normal(bias), "bias"));
  return in;
}
Tensor bias_of(V x) { return x.size() > 2 ? x[2] : Tensor(); }

void conv2d_row(Table& t, std::string name, unsigned modes, const Shape& x, const Shape& w, int stride, int padding,
                bool relu = false, ConvPath path = ConvPath::dispatch) {
  OpCase& r = t.add(std::move(name), modes, conv_inputs(x, w, Shape{w[0]}), [=](V v) {
    return conv2d(v[0], v[1], bias_of(v), {stride, padding, relu});
  });
  r.composed = [=](V v) {
    Tensor y = conv2d_composed(v[0], v[1], bias_of(v), stride, padding);
    return relu ? choreo::relu(y) : y;
  };
  r.kernels = conv_kernels({stride, stride, padding, padding, 1, 1}, path);
}

void conv1d_row(Table& t, std::string name, unsigned modes, const Shape& x, const Shape& w, int stride, int padding,
                int dilation, bool relu = false, bool bias = true, ConvPath path = ConvPath::dispatch) {
  OpCase& r = t.add(std::move(name), modes, conv_inputs(x, w, bias ? Shape{w[0]} : Shape{}), [=](V v) {
    return conv1d(v[0], v[1], bias_of(v), {stride, padding, dilation, relu});
  });
  r.composed = [=](V v) {
    Tensor y = conv1d_composed(v[0], v[1], bias_of(v), stride, padding, dilation);
    return relu ? choreo::relu(y) : y;
  };
  ConvParams p;
  p.sw = stride, p.pw = padding, p.dw = dilation;
  r.kernels = conv_kernels(p, path);
}

// weight [Ci, Co, K, K]
void conv_transpose2d_row(Table& t, std::string name, unsigned modes, const Shape& x, const Shape& w, int stride,
                          int padding, bool bias = true) {
  OpCase& r = t.add(std::move(name), modes, conv_inputs(x, w, bias ? Shape{w[1]} : Shape{}), [=](V v) {
    return conv_transpose2d(v[0], v[1], bias_of(v), {stride, padding});
  });
  r.composed = [=](V v) { return conv_transpose2d_composed(v[0], v[1], bias_of(v), stride, padding); };
  r.kernels = conv_transpose2d_kernels(stride, padding);
}

// The direct kernels called on their own, "same" padding (which may differ between H and W), at
// [N, Ci, H, W] with a [Co, Ci, KH, KW] kernel. No op: conv2d pads both dims alike.
void direct_row(Table& t, std::string name, index_t N, index_t Ci, index_t Co, index_t H, index_t W, index_t KH,
                index_t KW) {
  const int ph = static_cast<int>((KH - 1) / 2), pw = static_cast<int>((KW - 1) / 2);
  t.add(std::move(name), K, conv_inputs({N, Ci, H, W}, {Co, Ci, KH, KW}, Shape{Co})).kernels =
      conv_kernels({1, 1, ph, pw, 1, 1}, ConvPath::direct);
}

void conv_rows(Table& t) {
  // Finite differences at small sizes.
  conv1d_row(t, "conv1d", G, {2, 3, 9}, {4, 3, 3}, 1, 0, 1);
  conv1d_row(t, "conv1d stride 2 pad 1", G, {2, 3, 10}, {2, 3, 4}, 2, 1, 1);
  conv1d_row(t, "conv1d dilation 2 pad 2 no bias", G, {2, 2, 8}, {3, 2, 3}, 1, 2, 2, false, false);
  conv1d_row(t, "conv1d with fused relu", G, {2, 3, 10}, {4, 3, 4}, 2, 1, 1, true);
  conv2d_row(t, "conv2d", G, {2, 2, 5, 4}, {3, 2, 3, 2}, 1, 0);
  conv2d_row(t, "conv2d stride 2 pad 1", G, {2, 2, 6, 5}, {3, 2, 3, 3}, 2, 1);
  conv2d_row(t, "conv2d 1x1", G, {2, 3, 3, 4}, {2, 3, 1, 1}, 1, 0);
  conv2d_row(t, "conv2d with fused relu", G, {2, 2, 5, 4}, {3, 2, 3, 3}, 1, 1, true);
  conv_transpose2d_row(t, "conv_transpose2d kernel 2 stride 2", G, {2, 3, 3, 2}, {3, 2, 2, 2}, 2, 0);
  conv_transpose2d_row(t, "conv_transpose2d kernel 3 stride 2 pad 1", G, {1, 2, 3, 3}, {2, 3, 3, 3}, 2, 1);
  conv_transpose2d_row(t, "conv_transpose2d stride 1 no bias", G, {2, 2, 3, 4}, {2, 2, 3, 3}, 1, 1, false);

  // Fused against composed (the fused ReLU against relu(composed)), gradients checked too.
  for (int s : {1, 2})
    for (int p : {0, 1})
      for (bool relu : {false, true})
        conv2d_row(t, "conv2d s" + std::to_string(s) + " p" + std::to_string(p) + (relu ? " relu" : ""), G | C,
                   {2, 3, 7, 6}, {4, 3, 3, 2}, s, p, relu);
  struct Conv1d {
    int s, p, d;
  };
  for (Conv1d c : {Conv1d{1, 0, 1}, Conv1d{2, 1, 1}, Conv1d{1, 2, 2}, Conv1d{3, 2, 2}})
    for (bool relu : {false, true})
      conv1d_row(t,
                 "conv1d s" + std::to_string(c.s) + " p" + std::to_string(c.p) + " d" + std::to_string(c.d) +
                     (relu ? " relu" : ""),
                 G | C, {2, 3, 11}, {4, 3, 3}, c.s, c.p, c.d, relu);
  struct Transposed {
    index_t k;
    int s, p;
  };
  const Transposed transposed[] = {{2, 2, 0}, {3, 2, 1}, {3, 1, 1}, {4, 2, 1}};
  for (Transposed c : transposed)
    conv_transpose2d_row(
        t, "conv_transpose2d k" + std::to_string(c.k) + " s" + std::to_string(c.s) + " p" + std::to_string(c.p), G | C,
        {2, 3, 4, 3}, {3, 2, c.k, c.k}, c.s, c.p);

  // Fast kernels against the reference at realistic sizes.
  conv2d_row(t, "conv2d 2x32x24x16 3x3 pad 1", K, {2, 32, 24, 16}, {32, 32, 3, 3}, 1, 1);
  conv2d_row(t, "conv2d 2x32x24x16 3x3 stride 2 pad 1", K, {2, 32, 24, 16}, {16, 32, 3, 3}, 2, 1);
  conv2d_row(t, "conv2d 2x32x24x16 1x1", K, {2, 32, 24, 16}, {8, 32, 1, 1}, 1, 0);
  conv2d_row(t, "conv2d 2x32x64x64 3x3 pad 1 output positions span two im2col chunks", K, {2, 32, 64, 64},
             {8, 32, 3, 3}, 1, 1);
  conv2d_row(t, "conv2d 5x3 no pad batch 17 more samples than weight-gradient groups", K, {17, 3, 9, 7}, {4, 3, 5, 3},
             1, 0);
  conv1d_row(t, "conv1d 3x14x200 k5 pad 2", K, {3, 14, 200}, {16, 14, 5}, 1, 2, 1);
  conv1d_row(t, "conv1d 3x14x200 k5 dilation 2 pad 4", K, {3, 14, 200}, {16, 14, 5}, 1, 4, 2);
  conv1d_row(t, "conv1d 3x14x200 k4 stride 2 pad 1", K, {3, 14, 200}, {16, 14, 4}, 2, 1, 1);
  conv1d_row(t, "conv1d 3x14x200 k1", K, {3, 14, 200}, {16, 14, 1}, 1, 0, 1);
#if defined(__AVX512F__)
  // Edge geometries of the direct kernels: channel counts that leave remainders after every register
  // block, rows past one band, widths with a tail vector and more than one register tile per row,
  // and the generic (not unrolled) kernel-size path.
  direct_row(t, "direct conv 3x3 Co 13 H 21 W 115 tail vector and two tiles per row", 3, 5, 13, 21, 115, 3, 3);
  direct_row(t, "direct conv 3x3 batch 20 more samples than weight-gradient groups", 20, 2, 3, 5, 16, 3, 3);
  direct_row(t, "direct conv 1x1 Co 19 W 17", 2, 7, 19, 3, 17, 1, 1);
  direct_row(t, "direct conv 1-d k3 Co 9 W 50", 2, 6, 9, 1, 50, 1, 3);
  direct_row(t, "direct conv 1-d k5 Co 6 W 33", 2, 4, 6, 1, 33, 1, 5);
  direct_row(t, "direct conv 5x7 generic kernel-size path W 20", 2, 3, 5, 9, 20, 5, 7);
  // Strided conv1d through the polyphase split (and its saved phases).
  conv1d_row(t, "polyphase conv1d 3x14x1000 k5 stride 2 the CAU encoder's first layer", K, {3, 14, 1000}, {32, 14, 5},
             2, 2, 1, false, true, ConvPath::polyphase);
  conv1d_row(t, "polyphase conv1d 2x64x125 k5 stride 2 odd length", K, {2, 64, 125}, {64, 64, 5}, 2, 2, 1, false, true,
             ConvPath::polyphase);
  conv1d_row(t, "polyphase conv1d 2x5x200 k4 stride 2 even kernel", K, {2, 5, 200}, {7, 5, 4}, 2, 1, 1, false, true,
             ConvPath::polyphase);
  conv1d_row(t, "polyphase conv1d 2x3x100 k3 stride 3", K, {2, 3, 100}, {4, 3, 3}, 3, 1, 1, false, true,
             ConvPath::polyphase);
#endif
  // The second input size makes Co·KH·KW·H·W span two column chunks.
  struct Size {
    index_t Ci, H, W, Co;
  };
  for (Size z : {Size{32, 12, 8, 16}, Size{4, 64, 64, 32}})
    for (Transposed c : transposed)
      conv_transpose2d_row(t,
                           "conv_transpose2d 2x" + std::to_string(z.Ci) + "x" + std::to_string(z.H) + "x" +
                               std::to_string(z.W) + " k" + std::to_string(c.k) + " s" + std::to_string(c.s) + " p" +
                               std::to_string(c.p),
                           K, {2, z.Ci, z.H, z.W}, {z.Ci, z.Co, c.k, c.k}, c.s, c.p);

  // At sizes where the parallel paths run: batch splits, single-sample chunk splits.
  conv2d_row(t, "conv2d batch 6", D, {6, 16, 24, 20}, {16, 16, 3, 3}, 1, 1);
  conv2d_row(t, "conv2d batch 1 two position chunks", D, {1, 32, 64, 80}, {8, 32, 3, 3}, 1, 1);
  conv2d_row(t, "conv2d direct 3x3 batch 20 W 115", D, {20, 4, 19, 115}, {6, 4, 3, 3}, 1, 1);
  conv2d_row(t, "conv2d batch 20 stride 2", D, {20, 4, 16, 12}, {6, 4, 3, 3}, 2, 1);
  conv2d_row(t, "conv2d 1x1 batch 3", D, {3, 16, 40, 30}, {8, 16, 1, 1}, 1, 0);
  conv1d_row(t, "conv1d 6x14x1000 dilation 2", D, {6, 14, 1000}, {32, 14, 5}, 1, 4, 2);
  conv1d_row(t, "conv1d stride 2 polyphase split batch 20", D, {20, 14, 250}, {32, 14, 5}, 2, 2, 1);
  conv1d_row(t, "conv1d k5 direct batch 20", D, {20, 8, 100}, {8, 8, 5}, 1, 2, 1);
  conv_transpose2d_row(t, "conv_transpose2d 5x16x12x10", D, {5, 16, 12, 10}, {16, 8, 2, 2}, 2, 0);

  // What `choreo bench` validates its conv cases at (cases_micro.cpp times a batch of 48): the same
  // spatial sizes at a batch the double-accumulating reference gets through in seconds.
  conv2d_row(t, "bench conv2d", B, {3, 32, 192, 96}, {32, 32, 3, 3}, 1, 1);
  conv2d_row(t, "bench conv2d_direct", B, {3, 32, 192, 96}, {32, 32, 3, 3}, 1, 1, false, ConvPath::direct);
  conv1d_row(t, "bench conv1d", B, {8, 64, 1000}, {64, 64, 5}, 1, 2, 1);
  conv1d_row(t, "bench conv1d_direct", B, {8, 64, 1000}, {64, 64, 5}, 1, 2, 1, false, true, ConvPath::direct);
  conv_transpose2d_row(t, "bench conv_transpose2d", B, {3, 32, 96, 48}, {32, 32, 2, 2}, 2, 0);
}

// ---- pooling ------------------------------------------------------------------------------------------------
// Non-overlapping windows (k == s) send each input at most one window's gradient: exact. Overlapping
// ones add several in an order of the kernel's choosing.
Tolerance pool_tolerance(int k, int s) {
  Tolerance tol;
  tol.kernel_forward = 0;
  if (k == s) tol.kernel_backward = 0;
  return tol;
}

// Every window of a k = s = 2 pool holds a tie or NaN pattern: the first maximum (or first NaN) wins.
Input window_ties_and_nans(const Shape& s) {
  return with_fill(s, [](Tensor& t, Generator& g) {
    fill_normal(t, 0, 1, g);
    const Shape& x = t.shape();
    const index_t H = x[2], W = x[3];
    const real nan = std::numeric_limits<real>::quiet_NaN();
    for (index_t pl = 0; pl < x[0] * x[1]; ++pl)
      for (index_t oh = 0; oh < H / 2; ++oh)
        for (index_t ow = 0; ow < W / 2; ++ow) {
          real* w0 = t.data() + (pl * H + 2 * oh) * W + 2 * ow;
          real* w1 = w0 + W;
          switch ((ow + oh + pl) % 6) {
            case 0:
              w0[0] = w0[1] = w1[0] = w1[1] = 2;
              break;  // all equal: position 0
            case 1:
              w0[1] = w1[1] = 3, w0[0] = w1[0] = -1;
              break;  // tie at 1 and 3: position 1
            case 2:
              w1[0] = nan;
              break;  // a NaN wins
            case 3:
              w1[0] = w1[1] = nan;
              break;  // the first NaN wins
            case 4:
              w0[0] = w1[1] = 5;
              break;  // tie at 0 and 3: position 0
            default:
              break;  // random values
          }
        }
  });
}

void pool_rows(Table& t) {
  auto pool_row = [&t](std::string name, unsigned modes, Input x, int k, int s) {
    OpCase& r =
        t.add(std::move(name), modes, {named(std::move(x), "x")}, [k, s](V v) { return max_pool2d(v[0], k, s); });
    r.kernels = max_pool2d_kernels(k, s);
    r.tol = pool_tolerance(k, s);
  };
  pool_row("max_pool2d", G, distinct({2, 2, 4, 5}), 2, 2);
  pool_row("max_pool2d overlapping kernel 3 stride 2", G, distinct({1, 2, 5, 7}), 3, 2);
  // Ties planted at every 7th value: the first maximum must win.
  auto with_ties = [](const Shape& s) {
    Input in = normal(s);
    in.fill = [fill = in.fill](Tensor& x, Generator& g) {
      fill(x, g);
      for (index_t i = 0; i < x.numel(); i += 7) x.data()[i] = real(1.5);
    };
    return in;
  };
  for (int k : {2, 3})
    for (int s : {2, 3})
      if (s <= k)
        pool_row("max_pool2d 2x8x24x17 with ties kernel " + std::to_string(k) + " stride " + std::to_string(s), K,
                 with_ties({2, 8, 24, 17}), k, s);
  // More than one 64-output chunk of the 2x2 fast path, and an odd width.
  pool_row("max_pool2d 2x2 first maximum and first NaN of each window", K, window_ties_and_nans({1, 3, 8, 141}), 2, 2);
  pool_row("max_pool2d 4x16x48x32", D, normal({4, 16, 48, 32}), 2, 2);
  pool_row("bench max_pool2d", B, normal({48, 32, 192, 96}), 2, 2);
}

// ---- recurrent --------------------------------------------------------------------------------------------
// Through T steps the fast kernel's float rounding compounds in the backward pass.
Tolerance gru_tolerance() {
  Tolerance tol;
  tol.kernel_backward = 1e-4;
  return tol;
}

// x [N, T, I], h0 [N, Hd], weights [3Hd, I] and [3Hd, Hd], biases [3Hd], at the given scales.
std::vector<Input> gru_inputs(index_t N, index_t T, index_t I, index_t Hd, double h0_scale, double w_scale,
                              double b_scale) {
  return {named(normal({N, T, I}), "x"),
          named(normal({N, Hd}, h0_scale), "h0"),
          named(normal({3 * Hd, I}, w_scale), "weight_ih"),
          named(normal({3 * Hd, Hd}, w_scale), "weight_hh"),
          named(normal({3 * Hd}, b_scale), "bias_ih"),
          named(normal({3 * Hd}, b_scale), "bias_hh")};
}

void gru_rows(Table& t) {
  auto gru_op = [](V x) { return gru(x[0], x[1], x[2], x[3], x[4], x[5]); };
  auto full_row = [&](std::string name, unsigned modes, std::vector<Input> in) {
    OpCase& r = t.add(std::move(name), modes, std::move(in), gru_op);
    r.kernels = gru_kernels(true, true);
    r.tol = gru_tolerance();
    return &r;
  };
  full_row("gru", G, gru_inputs(2, 4, 3, 3, 0.5, 0.6, 0.5));
  full_row("gru batch 3", G | C, gru_inputs(3, 5, 4, 3, 0.5, 0.6, 0.5))->composed = [](V x) {
    return gru_composed(x[0], x[1], x[2], x[3], x[4], x[5]);
  };
  std::vector<Input> no_h0 = gru_inputs(3, 3, 2, 2, 0, 0.6, 0);
  t.add("gru zero h0 no biases", G, {no_h0[0], no_h0[2], no_h0[3]},
        [](V x) { return gru(x[0], Tensor(), x[1], x[2], Tensor(), Tensor()); });
  full_row("gru 4x25x30 hidden 16", K, gru_inputs(4, 25, 30, 16, 0.5, 0.25, 0.1));
  full_row("gru batch 80", D, gru_inputs(80, 12, 20, 64, 1, 1, 1));
  // The benchmark's GRU(192 -> 64) over 60 steps, no h0, at torch's init scale 1/√Hd.
  std::vector<Input> bench = gru_inputs(8, 60, 192, 64, 0, 0.125, 0.125);
  bench.erase(bench.begin() + 1);
  OpCase& b = t.add("bench gru", B, bench, [](V x) { return gru(x[0], Tensor(), x[1], x[2], x[3], x[4]); });
  b.kernels = gru_kernels(false, true);
  b.tol = gru_tolerance();
}

// x [N, T, I], h0 and c0 [N, Hd] (if with_state), weights [4Hd, I] and [4Hd, Hd], biases [4Hd],
// peephole [3Hd] (if with_peephole), at the given scales.
std::vector<Input> lstm_inputs(index_t N, index_t T, index_t I, index_t Hd, bool with_state, bool with_peephole,
                               double w_scale, double b_scale) {
  std::vector<Input> in{named(normal({N, T, I}), "x")};
  if (with_state) in.push_back(named(normal({N, Hd}, 0.5), "h0")), in.push_back(named(normal({N, Hd}, 0.5), "c0"));
  in.push_back(named(normal({4 * Hd, I}, w_scale), "weight_ih"));
  in.push_back(named(normal({4 * Hd, Hd}, w_scale), "weight_hh"));
  in.push_back(named(normal({4 * Hd}, b_scale), "bias_ih"));
  in.push_back(named(normal({4 * Hd}, b_scale), "bias_hh"));
  if (with_peephole) in.push_back(named(normal({3 * Hd}, 0.5), "peephole"));
  return in;
}

void lstm_rows(Table& t) {
  // With state: x, h0, c0, w_ih, w_hh, b_ih, b_hh[, peephole]. Without: x, w_ih, w_hh, b_ih, b_hh[, peephole].
  auto op_with_state = [](bool reverse) {
    return [reverse](V x) {
      return lstm(x[0], x[1], x[2], x[3], x[4], x[5], x[6], x.size() > 7 ? x[7] : Tensor(), reverse);
    };
  };
  auto composed_with_state = [](bool reverse) {
    return [reverse](V x) {
      return lstm_composed(x[0], x[1], x[2], x[3], x[4], x[5], x[6], x.size() > 7 ? x[7] : Tensor(), reverse);
    };
  };
  auto op_zero_state = [](bool reverse) {
    return [reverse](V x) {
      return lstm(x[0], Tensor(), Tensor(), x[1], x[2], x[3], x[4], x.size() > 5 ? x[5] : Tensor(), reverse);
    };
  };
  for (bool peep : {false, true})
    for (bool reverse : {false, true}) {
      const std::string tag = std::string(peep ? " peephole" : "") + (reverse ? " reverse" : "");
      t.add("lstm" + tag, G, lstm_inputs(2, 4, 3, 3, true, peep, 0.6, 0.5), op_with_state(reverse));
      OpCase& c = t.add("lstm batch 3" + tag, G | C, lstm_inputs(3, 5, 4, 3, true, peep, 0.6, 0.5),
                        op_with_state(reverse));
      c.composed = composed_with_state(reverse);
      OpCase& k = t.add("lstm 4x25x30 hidden 16" + tag, K, lstm_inputs(4, 25, 30, 16, false, peep, 0.25, 0.1),
                        op_zero_state(reverse));
      k.kernels = lstm_kernels(peep, reverse);
      k.tol = gru_tolerance();
    }
  std::vector<Input> bare = lstm_inputs(3, 3, 2, 2, false, false, 0.6, 0);
  t.add("lstm zero state no biases", G, {bare[0], bare[1], bare[2]},
        [](V x) { return lstm(x[0], Tensor(), Tensor(), x[1], x[2], Tensor(), Tensor()); });
  t.add("lstm batch 80 peephole", D, lstm_inputs(80, 12, 20, 64, true, true, 0.5, 0.5), op_with_state(false));
  t.add("lstm batch 80 reverse", D, lstm_inputs(80, 12, 20, 64, true, false, 0.5, 0.5), op_with_state(true));
}

// ---- losses -----------------------------------------------------------------------------------------------
// The per-quaternion angles hold to a few float ulps of π; the sum accumulates in double.
Tolerance geodesic_tolerance() {
  Tolerance tol;
  tol.kernel_forward = 1e-6;
  tol.kernel_backward = 1e-5;
  return tol;
}

void loss_rows(Table& t) {
  t.add("nll_loss with masking", G, {normal({5, 4})}, [](V x) { return nll_loss(x[0], {1, -100, 3, 0, -100}); });
  t.add("nll_loss ignore index 2", G, {normal({3, 4})}, [](V x) { return nll_loss(x[0], {2, 1, 2}, 2); });
  t.add("cross_entropy with masking", G, {normal({4, 5}, 2)}, [](V x) { return cross_entropy(x[0], {1, -100, 3, 0}); });
  // pred = target + an offset away from 0, so |pred − target| stays clear of its kink.
  t.add("l1_loss", G, {away_from_zero({3, 4}, 0.05), normal({3, 4})}, [](V x) { return l1_loss(x[0], x[1]); }).relate =
      [](std::vector<Tensor>& x, Generator&) { x[0] = add(x[1], x[0]); };
  t.add("l1_loss 300x400", D, {normal({300, 400}), normal({300, 400})}, [](V x) { return l1_loss(x[0], x[1]); });
  t.add("mse_loss", G, {normal({3, 4}), normal({3, 4})}, [](V x) { return mse_loss(x[0], x[1]); });

  auto geodesic_sum = [](V x) { return geodesic_loss(x[0], x[1]); };
  auto rotated_by = [](double angle) {
    return [angle](std::vector<Tensor>& x, Generator& g) { rotation_pairs(x[0], x[1], angle, g); };
  };
  t.add("geodesic sum", G, {normal({2, 3, 4}), normal({2, 3, 4})}, geodesic_sum);
  t.add("geodesic mean of rotations by 1 rad", G, {normal({5, 4}), normal({5, 4})}, [](V x) {
     return geodesic_loss(x[0], x[1], Reduction::Mean);
   }).relate = rotated_by(1.0);
  // Near 0 and π the angle's curvature is large: a smaller step, and the looser bound it needs.
  for (double angle : {1e-2, M_PI - 1e-2}) {
    OpCase& r = t.add(angle < 1 ? "geodesic near zero angle" : "geodesic near pi", G, {normal({6, 4}), normal({6, 4})},
                      geodesic_sum);
    r.relate = rotated_by(angle);
    r.tol.gradcheck = {1e-7, 1e-6, 1e-4};
  }
  t.add("geodesic 48x192", D, {normal({48, 192, 4}), normal({48, 192, 4})}, geodesic_sum);
  // Unit targets; every 97th prediction is −2 × its target: angle 0 through the double cover.
  OpCase& k = t.add("geodesic 5000 quaternions", K,
                    {named(normal({5000, 4}), "pred"), named(unit_quaternions({5000, 4}), "target")}, geodesic_sum);
  k.relate = [](std::vector<Tensor>& x, Generator&) {
    for (index_t q = 0; q < x[0].numel() / 4; q += 97)
      for (int j = 0; j < 4; ++j) x[0].data()[4 * q + j] = -2 * x[1].data()[4 * q + j];
  };
  k.kernels = geodesic_kernels();
  k.tol = geodesic_tolerance();
  // The benchmark computes the gradient of the prediction only, as torch_ref/micro.py does.
  Input target = named(unit_quaternions({48 * 192 * 24, 4}), "target");
  target.wants_grad = false;
  OpCase& b = t.add("bench geodesic", B, {named(normal({48 * 192 * 24, 4}), "pred"), target}, geodesic_sum);
  b.kernels = geodesic_kernels();
  b.tol = geodesic_tolerance();
}

// ---- kinematics -----------------------------------------------------------------------------------------
// Trees with branches (a joint with two children) and non-unit rotations (the normalisation's rule
// too). Offsets are differentiable as well (their gradient sums over the rows).
void kinematics_rows(Table& t) {
  auto offsets_input = [](Input in) { return named(std::move(in), "offsets"); };
  const std::vector<int> tree = {-1, 0, 1, 1, 3, 0};  // joints 2 and 3 share parent 1
  auto fk = [](std::vector<int> parents) {
    return [parents](V x) { return forward_kinematics(x[0], x[1], x[2], parents); };
  };
  t.add("forward_kinematics tree", G, {named(normal({4, 6, 4}), "rotations"), named(normal({4, 3}), "root"),
                                       offsets_input(normal({6, 3}))}, fk(tree));
  t.add("forward_kinematics batch of chains", G,
        {named(normal({2, 3, 5, 4}), "rotations"), named(normal({2, 3, 3}), "root"), offsets_input(normal({5, 3}, 2))},
        fk({-1, 0, 1, 2, 3}));
  t.add("forward_kinematics root only", G, {named(normal({3, 1, 4}), "rotations"), named(normal({3, 3}), "root"),
                                            offsets_input(normal({1, 3}))}, fk({-1}));
  // The 21-joint dance skeleton's shape of tree over a training batch (threads split the rows).
  const std::vector<int> body = {-1, 0, 1, 2, 3, 2, 5, 6, 7, 2, 9, 10, 11, 0, 13, 14, 15, 0, 17, 18, 19};
  t.add("forward_kinematics 16x192x21", D, {normal({16, 192, 21, 4}), normal({16, 192, 3}), offsets_input(normal({21, 3}))},
        fk(body));
}

std::vector<OpCase> build_table() {
  Table t;
  elementwise_rows(t);
  linalg_rows(t);
  reduction_rows(t);
  shape_rows(t);
  conv_rows(t);
  pool_rows(t);
  gru_rows(t);
  lstm_rows(t);
  loss_rows(t);
  kinematics_rows(t);
  std::set<std::string> names;
  for (const OpCase& r : t.rows)
    if (!names.insert(r.name).second) throw std::logic_error("op_cases.cpp: two rows are named '" + r.name + "'");
  return std::move(t.rows);
}

}  // namespace

const std::vector<OpCase>& op_cases() {
  static const std::vector<OpCase> rows = build_table();
  return rows;
}

const OpCase& find_op_case(const std::string& name) {
  for (const OpCase& r : op_cases())
    if (r.name == name) return r;
  throw std::invalid_argument("no op case named '" + name + "'");
}

}  // namespace choreo::opcases
