// Elementwise ops (binary with NumPy broadcasting, unary, scalar) and dropout, each with its
// derivative rule right next to its forward. Every rule ADDS into the input gradients.
#include <cmath>
#include <stdexcept>

#include "core/autograd.h"
#include "core/fastmath.h"
#include "core/ops.h"
#include "core/ops_util.h"

namespace choreo {
namespace {

using detail::kParallelMin;

// ---- broadcasting geometry ----------------------------------------------------------------------
// Both shapes are right-aligned into 4 dims; a size-1 dim of an input gets stride 0 when it stretches.
struct Broadcast {
  Shape out;
  index_t od[4];      // output dims, padded to 4 at the front
  index_t sa[4], sb[4];  // element strides of a and b over those dims (0 = broadcast)
  bool same = false;  // a, b and out all have the same shape (the fast path)
};

Broadcast make_broadcast(const char* op, const Shape& a, const Shape& b) {
  Broadcast g;
  g.same = (a == b);
  const int nd = std::max(a.ndim, b.ndim);
  Shape& out = g.out;  // built in place (no temporary vector)
  out.ndim = nd;
  index_t da4[4] = {1, 1, 1, 1}, db4[4] = {1, 1, 1, 1};
  for (int i = 0; i < nd; ++i) {
    const int ia = i - (nd - a.ndim), ib = i - (nd - b.ndim);
    const index_t da = ia >= 0 ? a[ia] : 1, db = ib >= 0 ? b[ib] : 1;
    if (da != db && da != 1 && db != 1)
      throw std::invalid_argument(std::string(op) + ": shapes " + a.str() + " and " + b.str() +
                                  " do not broadcast");
    out.d[static_cast<size_t>(i)] = (da == 1) ? db : da;
    da4[4 - nd + i] = da;
    db4[4 - nd + i] = db;
  }
  index_t stride_a = 1, stride_b = 1;
  for (int i = 3; i >= 0; --i) {
    g.od[i] = (4 - nd + 0 <= i) ? out.d[static_cast<size_t>(i - (4 - nd))] : 1;
    g.sa[i] = (da4[i] == 1) ? 0 : stride_a;
    g.sb[i] = (db4[i] == 1) ? 0 : stride_b;
    stride_a *= da4[i];
    stride_b *= db4[i];
  }
  return g;
}

// Calls f(out_index, a_index, b_index) over the output in row-major order (serial: used where the
// order matters, i.e. when gradients accumulate into a broadcast input).
template <class F>
void for_each_broadcast(const Broadcast& g, F&& f) {
  index_t o = 0;
  for (index_t i0 = 0; i0 < g.od[0]; ++i0)
    for (index_t i1 = 0; i1 < g.od[1]; ++i1)
      for (index_t i2 = 0; i2 < g.od[2]; ++i2) {
        index_t ia = i0 * g.sa[0] + i1 * g.sa[1] + i2 * g.sa[2];
        index_t ib = i0 * g.sb[0] + i1 * g.sb[1] + i2 * g.sb[2];
        for (index_t i3 = 0; i3 < g.od[3]; ++i3, ++o, ia += g.sa[3], ib += g.sb[3]) f(o, ia, ib);
      }
}

// A binary op is a struct with  f(x, y)  and the partials  dx(x, y, out), dy(x, y, out).
template <class Op>
Tensor binary(const char* name, const Tensor& a, const Tensor& b) {
  const Broadcast g = make_broadcast(name, a.shape(), b.shape());
  Tensor out = Tensor::empty(g.out);
  const real* pa = a.data();
  const real* pb = b.data();
  real* po = out.data();
  if (g.same) {
    const index_t n = out.numel();
    detail::parallel_for(n > kParallelMin, n, [&](index_t i) {
      po[i] = Op::f(pa[i], pb[i]);
    });
  } else {
    for_each_broadcast(g, [&](index_t o, index_t ia, index_t ib) { po[o] = Op::f(pa[ia], pb[ib]); });
  }
  // Saves the inputs (a, b); the output values come from the node's own TensorImpl.
  return record(out, name, {a, b}, [a, b, g](TensorImpl& o) {
    const real* go = o.grad.data();
    const real* y = o.data.data();
    const real* pa = a.data();
    const real* pb = b.data();
    real* ga = grad_of(a);
    real* gb = grad_of(b);
    if (g.same) {
      const index_t n = o.shape.numel();
      detail::parallel_for(n > kParallelMin, n, [&](index_t i) {
        if (ga) ga[i] += go[i] * Op::dx(pa[i], pb[i], y[i]);
        if (gb) gb[i] += go[i] * Op::dy(pa[i], pb[i], y[i]);
      });
    } else {
      for_each_broadcast(g, [&](index_t i, index_t ia, index_t ib) {
        if (ga) ga[ia] += go[i] * Op::dx(pa[ia], pb[ib], y[i]);
        if (gb) gb[ib] += go[i] * Op::dy(pa[ia], pb[ib], y[i]);
      });
    }
  });
}

struct AddOp {
  static real f(real x, real y) { return x + y; }
  static real dx(real, real, real) { return 1; }
  static real dy(real, real, real) { return 1; }
};
struct SubOp {
  static real f(real x, real y) { return x - y; }
  static real dx(real, real, real) { return 1; }
  static real dy(real, real, real) { return -1; }
};
struct MulOp {
  static real f(real x, real y) { return x * y; }
  static real dx(real, real y, real) { return y; }
  static real dy(real x, real, real) { return x; }
};
struct DivOp {
  static real f(real x, real y) { return x / y; }
  static real dx(real, real y, real) { return 1 / y; }
  static real dy(real, real y, real out) { return -out / y; }  // d(x/y)/dy = -x/y² = -out/y
};

// A unary op: forward f(x) and derivative d(x, y) with y = f(x) (whichever is cheaper to use).
template <class F, class D>
Tensor unary(const char* name, const Tensor& a, F f, D d) {
  Tensor out = Tensor::empty(a.shape());
  const real* pa = a.data();
  real* po = out.data();
  const index_t n = a.numel();
  detail::parallel_for(n > kParallelMin, n, [&](index_t i) {
    po[i] = f(pa[i]);
  });
  // Saves the input a; the output values are read from the node's own TensorImpl.
  return record(out, name, {a}, [a, d](TensorImpl& o) {
    const GradSlot ga = grad_slot(a);
    if (!ga.data) return;
    const real* go = o.grad.data();
    const real* y = o.data.data();
    const real* x = a.data();
    const index_t n = o.shape.numel();
    real* g = ga.data;
    if (ga.fresh)  // the first gradient to arrive: write it (no zero-fill, no read)
      detail::parallel_for(n > kParallelMin, n, [&](index_t i) { g[i] = go[i] * d(x[i], y[i]); });
    else
      detail::parallel_for(n > kParallelMin, n, [&](index_t i) { g[i] += go[i] * d(x[i], y[i]); });
  });
}

}  // namespace

Tensor add(const Tensor& a, const Tensor& b) { return binary<AddOp>("add", a, b); }
Tensor sub(const Tensor& a, const Tensor& b) { return binary<SubOp>("sub", a, b); }
Tensor mul(const Tensor& a, const Tensor& b) { return binary<MulOp>("mul", a, b); }
Tensor div(const Tensor& a, const Tensor& b) { return binary<DivOp>("div", a, b); }

Tensor add_scalar(const Tensor& a, real s) {
  return unary("add_scalar", a, [s](real x) { return x + s; }, [](real, real) { return real(1); });
}
Tensor mul_scalar(const Tensor& a, real s) {
  return unary("mul_scalar", a, [s](real x) { return x * s; }, [s](real, real) { return s; });
}
Tensor neg(const Tensor& a) {
  return unary("neg", a, [](real x) { return -x; }, [](real, real) { return real(-1); });
}
Tensor relu(const Tensor& a) {
  // d/dx at exactly 0 is taken as 0 (PyTorch's convention).
  return unary("relu", a, [](real x) { return x > 0 ? x : real(0); },
               [](real x, real) { return x > 0 ? real(1) : real(0); });
}
Tensor sigmoid(const Tensor& a) {
  // core/fastmath.h: vectorisable, split by sign so exp never overflows; the GRU kernel uses the same.
  return unary("sigmoid", a, [](real x) { return fast::sigmoid(x); }, [](real, real y) { return y * (real(1) - y); });
}
Tensor tanh(const Tensor& a) {
  return unary("tanh", a, [](real x) { return fast::tanh(x); }, [](real, real y) { return real(1) - y * y; });
}
Tensor exp(const Tensor& a) {
  return unary("exp", a, [](real x) { return std::exp(x); }, [](real, real y) { return y; });
}
Tensor log(const Tensor& a) {
  return unary("log", a, [](real x) { return std::log(x); }, [](real x, real) { return real(1) / x; });
}
Tensor sqrt(const Tensor& a) {
  return unary("sqrt", a, [](real x) { return std::sqrt(x); }, [](real, real y) { return real(0.5) / y; });
}
Tensor square(const Tensor& a) {
  return unary("square", a, [](real x) { return x * x; }, [](real x, real) { return 2 * x; });
}
Tensor abs(const Tensor& a) {
  // Gradient sign(x), 0 at exactly 0 (PyTorch's convention).
  return unary("abs", a, [](real x) { return std::abs(x); },
               [](real x, real) { return x > 0 ? real(1) : (x < 0 ? real(-1) : real(0)); });
}

// ---- dropout ------------------------------------------------------------------------------------
// Element i keeps iff word (i % 4) of Philox block (base + i/4) is >= p·2^32. Backward recomputes the
// same mask from (seed, base) instead of storing it: that pair and p are all it saves.
namespace {
inline bool dropout_keep(const Generator& gen, std::uint64_t base, index_t i, double p) {
  const auto blk = gen.block(base + static_cast<std::uint64_t>(i / 4));
  return static_cast<double>(blk[static_cast<size_t>(i % 4)]) * (1.0 / 4294967296.0) >= p;
}
}  // namespace

Tensor dropout(const Tensor& a, real p, Generator& gen, bool training) {
  if (!(p >= 0 && p <= 1))
    throw std::invalid_argument("dropout: p must be in [0, 1], got " + std::to_string(p));
  if (!training || p == 0) return a;
  const index_t n = a.numel();
  const std::uint64_t base = gen.reserve(static_cast<std::uint64_t>((n + 3) / 4));
  const Generator g = gen;  // the block function only depends on the seed
  const double pd = p;
  const real scale = (p >= 1) ? real(0) : real(1) / (real(1) - p);
  Tensor out = Tensor::empty(a.shape());
  const real* x = a.data();
  real* y = out.data();
  detail::parallel_for(n > kParallelMin / 8, n, [&](index_t i) {
    y[i] = dropout_keep(g, base, i, pd) ? x[i] * scale : real(0);
  });
  return record(out, "dropout", {a}, [a, g, base, pd, scale](TensorImpl& o) {
    real* ga = grad_of(a);
    if (!ga) return;
    const real* go = o.grad.data();
    const index_t n = o.shape.numel();
    detail::parallel_for(n > kParallelMin / 8, n, [&](index_t i) {
      if (dropout_keep(g, base, i, pd)) ga[i] += go[i] * scale;
    });
  });
}

}  // namespace choreo
