// The heavy ops' kernel pairs and composed references for the op-case table (see op_case_paths.h).
#include "benchmarks/op_case_paths.h"

#include "core/kernels.h"
#include "core/kernels_direct.h"
#include "core/ops.h"

namespace choreo::opcases {
namespace {

using kernels::ConvGeom;

// An optional input (a bias, h0) and its gradient buffer: nullptr when the row has no input k.
const real* in_or_null(const KernelBuffers& b, int k) { return k < b.n ? b.in[static_cast<size_t>(k)] : nullptr; }
real* grad_or_null(const KernelBuffers& b, int k) { return k < b.n ? b.grad[static_cast<size_t>(k)] : nullptr; }
const Shape& shape(const KernelBuffers& b, int k) { return b.shape[static_cast<size_t>(k)]; }

// ---- conv1d / conv2d ----------------------------------------------------------------------------------
ConvGeom conv_geom(const KernelBuffers& b, const ConvParams& p) {
  const Shape &x = shape(b, 0), &w = shape(b, 1);
  const bool one_d = x.ndim == 3;
  ConvGeom g;
  g.N = x[0], g.Ci = x[1], g.H = one_d ? 1 : x[2], g.W = x[-1];
  g.Co = w[0], g.KH = one_d ? 1 : w[2], g.KW = w[-1];
  g.sw = p.sw, g.pw = p.pw, g.dw = p.dw;
  if (!one_d) g.sh = p.sh, g.ph = p.ph, g.dh = p.dh;
  return g.finish();
}
bool one_d(const KernelBuffers& b) { return shape(b, 0).ndim == 3; }

// A kernel pair whose fast and reference kernels share one signature: `forward` and `backward` adapt
// a kernel of that signature to KernelFn, and serve both.
template <class ForwardOf, class BackwardOf, class Fwd, class Bwd>
void set_paths(Kernels& k, ForwardOf forward, BackwardOf backward, Fwd fwd, Fwd fwd_ref, Bwd bwd, Bwd bwd_ref) {
  k.forward = forward(fwd), k.forward_ref = forward(fwd_ref);
  k.backward = backward(bwd), k.backward_ref = backward(bwd_ref);
}

// The first input's shape with its last dim set to n (linear's and matmul's output).
Shape with_last_dim(Shape s, index_t n) {
  s.d[static_cast<size_t>(s.ndim - 1)] = n;
  return s;
}

}  // namespace

Kernels conv_kernels(ConvParams p, ConvPath path) {
  Kernels k;
  k.out_shape = [p](const KernelBuffers& b) {
    const ConvGeom g = conv_geom(b, p);
    return one_d(b) ? Shape{g.N, g.Co, g.Wo} : Shape{g.N, g.Co, g.Ho, g.Wo};
  };
  k.fuses_relu = k.overwrites_dinp = true;
  k.forward_ref = [p](const KernelBuffers& b) {
    const ConvGeom g = conv_geom(b, p);
    (one_d(b) ? kernels::conv1d_forward_ref : kernels::conv2d_forward_ref)(b.out, b.in[0], b.in[1], in_or_null(b, 2),
                                                                           g);
  };
  k.backward_ref = [p](const KernelBuffers& b) {
    const ConvGeom g = conv_geom(b, p);
    (one_d(b) ? kernels::conv1d_backward_ref : kernels::conv2d_backward_ref)(b.grad[0], b.grad[1], grad_or_null(b, 2),
                                                                             b.dout, b.in[0], b.in[1], g);
  };
  if (path == ConvPath::direct) {
    // The direct kernels' last argument is a pre-padded input, not a saved state: they keep none.
    k.forward = [p](const KernelBuffers& b) {
      kernels::conv_direct_forward(b.out, b.in[0], b.in[1], in_or_null(b, 2), conv_geom(b, p), b.relu);
    };
    k.backward = [p](const KernelBuffers& b) {
      kernels::conv_direct_backward(b.grad[0], b.grad[1], grad_or_null(b, 2), b.dout, b.in[0], b.in[1], conv_geom(b, p),
                                    b.overwrite_dinp);
    };
    k.unsupported = [p](const KernelBuffers& b) {
      return kernels::conv_direct_ok(conv_geom(b, p)) ? "" : "the direct kernels do not take this geometry";
    };
    return k;
  }
  k.forward = [p](const KernelBuffers& b) {
    const ConvGeom g = conv_geom(b, p);
    (one_d(b) ? kernels::conv1d_forward : kernels::conv2d_forward)(b.out, b.in[0], b.in[1], in_or_null(b, 2), g, b.relu,
                                                                   b.state);
  };
  k.backward = [p](const KernelBuffers& b) {
    const ConvGeom g = conv_geom(b, p);
    (one_d(b) ? kernels::conv1d_backward : kernels::conv2d_backward)(b.grad[0], b.grad[1], grad_or_null(b, 2), b.dout,
                                                                     b.in[0], b.in[1], g, b.overwrite_dinp, b.state);
  };
  k.state = KernelState::saved_input;
  k.state_size = [p](const KernelBuffers& b) { return kernels::conv2d_saved_size(conv_geom(b, p)); };
  if (path == ConvPath::polyphase)
    k.unsupported = [p](const KernelBuffers& b) {
      return kernels::conv_polyphase_ok(conv_geom(b, p)) ? "" : "the polyphase split does not take this geometry";
    };
  return k;
}

// ---- conv_transpose2d ---------------------------------------------------------------------------------
Kernels conv_transpose2d_kernels(int stride, int padding) {
  auto geom = [stride, padding](const KernelBuffers& b) {
    const Shape &x = shape(b, 0), &w = shape(b, 1);
    return kernels::conv_transpose2d_geom(x[0], x[1], x[2], x[3], w[1], w[2], w[3], stride, padding);
  };
  Kernels k;
  k.out_shape = [geom](const KernelBuffers& b) {
    const ConvGeom g = geom(b);
    return Shape{g.N, g.Co, g.Ho, g.Wo};
  };
  k.forward = [geom](const KernelBuffers& b) {
    kernels::conv_transpose2d_forward(b.out, b.in[0], b.in[1], in_or_null(b, 2), geom(b));
  };
  k.forward_ref = [geom](const KernelBuffers& b) {
    kernels::conv_transpose2d_forward_ref(b.out, b.in[0], b.in[1], in_or_null(b, 2), geom(b));
  };
  k.backward = [geom](const KernelBuffers& b) {
    kernels::conv_transpose2d_backward(b.grad[0], b.grad[1], grad_or_null(b, 2), b.dout, b.in[0], b.in[1], geom(b));
  };
  k.backward_ref = [geom](const KernelBuffers& b) {
    kernels::conv_transpose2d_backward_ref(b.grad[0], b.grad[1], grad_or_null(b, 2), b.dout, b.in[0], b.in[1], geom(b));
  };
  return k;
}

// ---- max_pool2d -----------------------------------------------------------------------------------------
Kernels max_pool2d_kernels(int kernel, int stride) {
  Kernels k;
  k.out_shape = [=](const KernelBuffers& b) {
    const Shape& x = shape(b, 0);
    return Shape{x[0], x[1], (x[2] - kernel) / stride + 1, (x[3] - kernel) / stride + 1};
  };
  using Fwd = void (*)(real*, const real*, index_t, index_t, index_t, index_t, int, int);
  using Bwd = void (*)(real*, const real*, const real*, index_t, index_t, index_t, index_t, int, int);
  auto forward = [=](Fwd f) {
    return [=](const KernelBuffers& b) {
      const Shape& x = shape(b, 0);
      f(b.out, b.in[0], x[0], x[1], x[2], x[3], kernel, stride);
    };
  };
  auto backward = [=](Bwd f) {
    return [=](const KernelBuffers& b) {
      const Shape& x = shape(b, 0);
      f(b.grad[0], b.dout, b.in[0], x[0], x[1], x[2], x[3], kernel, stride);
    };
  };
  set_paths(k, forward, backward, kernels::max_pool2d_forward, kernels::max_pool2d_forward_ref,
            kernels::max_pool2d_backward, kernels::max_pool2d_backward_ref);
  return k;
}

// ---- linear, matmul -------------------------------------------------------------------------------------
Kernels linear_kernels() {
  Kernels k;
  k.out_shape = [](const KernelBuffers& b) { return with_last_dim(shape(b, 0), shape(b, 1)[0]); };
  // M rows of I features into O outputs
  auto dims = [](const KernelBuffers& b, index_t& M, index_t& I, index_t& O) {
    I = shape(b, 1)[1], O = shape(b, 1)[0], M = shape(b, 0).numel() / I;
  };
  using Fwd = void (*)(real*, const real*, const real*, const real*, index_t, index_t, index_t);
  using Bwd = void (*)(real*, real*, real*, const real*, const real*, const real*, index_t, index_t, index_t);
  auto forward = [=](Fwd f) {
    return [=](const KernelBuffers& b) {
      index_t M, I, O;
      dims(b, M, I, O);
      f(b.out, b.in[0], b.in[1], in_or_null(b, 2), M, I, O);
    };
  };
  auto backward = [=](Bwd f) {
    return [=](const KernelBuffers& b) {
      index_t M, I, O;
      dims(b, M, I, O);
      f(b.grad[0], b.grad[1], grad_or_null(b, 2), b.dout, b.in[0], b.in[1], M, I, O);
    };
  };
  set_paths(k, forward, backward, kernels::linear_forward, kernels::linear_forward_ref, kernels::linear_backward,
            kernels::linear_backward_ref);
  return k;
}

Kernels matmul_kernels() {
  Kernels k;
  k.out_shape = [](const KernelBuffers& b) { return with_last_dim(shape(b, 0), shape(b, 1)[-1]); };
  // B products of [M, K] x [K, Nc]
  auto dims = [](const KernelBuffers& b, index_t& B, index_t& M, index_t& K, index_t& Nc) {
    const Shape& a = shape(b, 0);
    B = a.ndim == 3 ? a[0] : 1, M = a[-2], K = a[-1], Nc = shape(b, 1)[-1];
  };
  using Fwd = void (*)(real*, const real*, const real*, index_t, index_t, index_t, index_t);
  using Bwd = void (*)(real*, real*, const real*, const real*, const real*, index_t, index_t, index_t, index_t);
  auto forward = [=](Fwd f) {
    return [=](const KernelBuffers& b) {
      index_t B, M, K, Nc;
      dims(b, B, M, K, Nc);
      f(b.out, b.in[0], b.in[1], B, M, K, Nc);
    };
  };
  auto backward = [=](Bwd f) {
    return [=](const KernelBuffers& b) {
      index_t B, M, K, Nc;
      dims(b, B, M, K, Nc);
      f(b.grad[0], b.grad[1], b.dout, b.in[0], b.in[1], B, M, K, Nc);
    };
  };
  set_paths(k, forward, backward, kernels::matmul_forward, kernels::matmul_forward_ref, kernels::matmul_backward,
            kernels::matmul_backward_ref);
  return k;
}

// ---- GRU --------------------------------------------------------------------------------------------------
Kernels gru_kernels(bool with_h0, bool with_biases) {
  // Where each argument sits in the row's inputs (-1: absent).
  const int h0 = with_h0 ? 1 : -1, w_ih = with_h0 ? 2 : 1, w_hh = w_ih + 1;
  const int b_ih = with_biases ? w_hh + 1 : -1, b_hh = with_biases ? w_hh + 2 : -1;
  auto in = [](const KernelBuffers& b, int k) { return k < 0 ? nullptr : b.in[static_cast<size_t>(k)]; };
  auto grad = [](const KernelBuffers& b, int k) { return k < 0 ? nullptr : b.grad[static_cast<size_t>(k)]; };
  // N sequences of T steps, I input features, Hd hidden
  auto dims = [=](const KernelBuffers& b, index_t& N, index_t& T, index_t& I, index_t& Hd) {
    N = shape(b, 0)[0], T = shape(b, 0)[1], I = shape(b, 0)[2], Hd = shape(b, w_hh)[1];
  };
  using Fwd = void (*)(real*, real*, const real*, const real*, const real*, const real*, const real*, const real*,
                       index_t, index_t, index_t, index_t);
  using Bwd = void (*)(real*, real*, real*, real*, real*, real*, const real*, const real*, const real*, const real*,
                       const real*, const real*, const real*, index_t, index_t, index_t, index_t);
  auto forward = [=](Fwd f) {
    return [=](const KernelBuffers& b) {
      index_t N, T, I, Hd;
      dims(b, N, T, I, Hd);
      f(b.out, b.state, b.in[0], in(b, h0), in(b, w_ih), in(b, w_hh), in(b, b_ih), in(b, b_hh), N, T, I, Hd);
    };
  };
  auto backward = [=](Bwd f) {
    return [=](const KernelBuffers& b) {
      index_t N, T, I, Hd;
      dims(b, N, T, I, Hd);
      f(b.grad[0], grad(b, h0), grad(b, w_ih), grad(b, w_hh), grad(b, b_ih), grad(b, b_hh), b.dout, b.out, b.state,
        b.in[0], in(b, h0), in(b, w_ih), in(b, w_hh), N, T, I, Hd);
    };
  };
  Kernels k;
  k.out_shape = [=](const KernelBuffers& b) {
    index_t N, T, I, Hd;
    dims(b, N, T, I, Hd);
    return Shape{N, T, Hd};
  };
  k.state = KernelState::cache;
  k.state_size = [=](const KernelBuffers& b) {
    index_t N, T, I, Hd;
    dims(b, N, T, I, Hd);
    return N * T * 4 * Hd;  // per step (r, z, n, W_hn h + b_hn)
  };
  set_paths(k, forward, backward, kernels::gru_forward, kernels::gru_forward_ref, kernels::gru_backward,
            kernels::gru_backward_ref);
  return k;
}

// ---- LSTM -------------------------------------------------------------------------------------------------
Kernels lstm_kernels(bool with_peephole, bool reverse) {
  // Inputs: x, w_ih, w_hh, b_ih, b_hh, then the peephole if the row has one.
  const int peep = with_peephole ? 5 : -1;
  auto in = [](const KernelBuffers& b, int k) { return k < 0 ? nullptr : b.in[static_cast<size_t>(k)]; };
  auto grad = [](const KernelBuffers& b, int k) { return k < 0 ? nullptr : b.grad[static_cast<size_t>(k)]; };
  // N sequences of T steps, I input features, Hd hidden
  auto dims = [](const KernelBuffers& b, index_t& N, index_t& T, index_t& I, index_t& Hd) {
    N = shape(b, 0)[0], T = shape(b, 0)[1], I = shape(b, 0)[2], Hd = shape(b, 2)[1];
  };
  using Fwd = void (*)(real*, real*, const real*, const real*, const real*, const real*, const real*, const real*,
                       const real*, const real*, index_t, index_t, index_t, index_t, bool, real*);
  using Bwd = void (*)(real*, real*, real*, real*, real*, real*, real*, real*, const real*, const real*, const real*,
                       const real*, const real*, const real*, const real*, const real*, const real*, index_t, index_t,
                       index_t, index_t, bool);
  auto forward = [=](Fwd f) {
    return [=](const KernelBuffers& b) {
      index_t N, T, I, Hd;
      dims(b, N, T, I, Hd);
      f(b.out, b.state, b.in[0], nullptr, nullptr, b.in[1], b.in[2], b.in[3], b.in[4], in(b, peep), N, T, I, Hd,
        reverse, nullptr);
    };
  };
  auto backward = [=](Bwd f) {
    return [=](const KernelBuffers& b) {
      index_t N, T, I, Hd;
      dims(b, N, T, I, Hd);
      f(b.grad[0], nullptr, nullptr, b.grad[1], b.grad[2], b.grad[3], b.grad[4], grad(b, peep), b.dout, b.out, b.state,
        b.in[0], nullptr, nullptr, b.in[1], b.in[2], in(b, peep), N, T, I, Hd, reverse);
    };
  };
  Kernels k;
  k.out_shape = [=](const KernelBuffers& b) {
    index_t N, T, I, Hd;
    dims(b, N, T, I, Hd);
    return Shape{N, T, Hd};
  };
  k.state = KernelState::cache;
  k.state_size = [=](const KernelBuffers& b) {
    index_t N, T, I, Hd;
    dims(b, N, T, I, Hd);
    return N * T * 5 * Hd;  // per step (i, f, g, o, c)
  };
  set_paths(k, forward, backward, kernels::lstm_forward, kernels::lstm_forward_ref, kernels::lstm_backward,
            kernels::lstm_backward_ref);
  return k;
}

// ---- geodesic loss --------------------------------------------------------------------------------------
Kernels geodesic_kernels() {
  auto quaternions = [](const KernelBuffers& b) { return shape(b, 0).numel() / 4; };
  using Fwd = double (*)(real*, const real*, const real*, index_t);
  using Bwd = void (*)(real*, real*, real, const real*, const real*, index_t);
  auto forward = [=](Fwd f) {
    return [=](const KernelBuffers& b) { b.out[0] = static_cast<real>(f(b.state, b.in[0], b.in[1], quaternions(b))); };
  };
  // The upstream gradient of the scalar loss is the kernels' scale.
  auto backward = [=](Bwd f) {
    return [=](const KernelBuffers& b) { f(b.grad[0], b.grad[1], b.dout[0], b.in[0], b.in[1], quaternions(b)); };
  };
  Kernels k;
  k.out_shape = [](const KernelBuffers&) { return Shape{}; };
  k.state = KernelState::extra_output;
  k.state_size = quaternions;
  set_paths(k, forward, backward, kernels::geodesic_forward, kernels::geodesic_forward_ref, kernels::geodesic_backward,
            kernels::geodesic_backward_ref);
  return k;
}

// ---- composed references ----------------------------------------------------------------------------------
namespace {

// Picks indices start + i·s (i < n) of dim 1 of a 3-d tensor [A, L, B] (needs L >= start + n·s).
Tensor strided(const Tensor& a, index_t start, index_t n, index_t s) {
  const index_t A = a.size(0), B = a.size(2);
  Tensor t = slice(a, 1, start, start + n * s);
  t = reshape(t, Shape{A, n, s * B});
  return slice(t, 2, 0, B);
}

// A conv2d composed from pad, slice, reshape, transpose, linear and add. tap(kh, kw) gives the
// [Co, Ci] matrix of that kernel tap.
Tensor conv_composed(const Tensor& x, const std::function<Tensor(index_t, index_t)>& tap, const Tensor& bias,
                     index_t KH, index_t KW, const ConvParams& p) {
  const index_t N = x.size(0), Ci = x.size(1), H = x.size(2), W = x.size(3);
  const index_t Ho = (H + 2 * p.ph - p.dh * (KH - 1) - 1) / p.sh + 1;
  const index_t Wo = (W + 2 * p.pw - p.dw * (KW - 1) - 1) / p.sw + 1;
  // Pad by the conv padding plus one stride of slack so every strided slice stays in range.
  Tensor xp = pad(pad(x, 2, p.ph, p.ph + p.sh), 3, p.pw, p.pw + p.sw);
  const index_t Hp = xp.size(2), Wp = xp.size(3);
  Tensor x3 = reshape(xp, Shape{N * Ci, Hp, Wp});
  Tensor y;
  for (index_t kh = 0; kh < KH; ++kh) {
    Tensor rows = strided(x3, kh * p.dh, Ho, p.sh);  // [N·Ci, Ho, Wp]
    Tensor rows3 = reshape(rows, Shape{N * Ci * Ho, Wp, 1});
    for (index_t kw = 0; kw < KW; ++kw) {
      Tensor cols = strided(rows3, kw * p.dw, Wo, p.sw);                     // [N·Ci·Ho, Wo, 1]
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

}  // namespace

Tensor conv2d_composed(const Tensor& x, const Tensor& weight, const Tensor& bias, int stride, int padding) {
  const ConvParams p{stride, stride, padding, padding, 1, 1};
  return conv_composed(
      x, [&](index_t kh, index_t kw) { return conv_tap(weight, kh, kw); }, bias, weight.size(2), weight.size(3), p);
}

Tensor conv1d_composed(const Tensor& x, const Tensor& weight, const Tensor& bias, int stride, int padding,
                       int dilation) {
  const index_t N = x.size(0), Ci = x.size(1), L = x.size(2), Co = weight.size(0), K = weight.size(2);
  auto tap = [&](index_t, index_t k) { return reshape(slice(weight, 2, k, k + 1), Shape{Co, Ci}); };
  ConvParams p;
  p.sw = stride, p.pw = padding, p.dw = dilation;
  Tensor y = conv_composed(reshape(x, Shape{N, Ci, 1, L}), tap, bias, 1, K, p);
  return reshape(y, Shape{N, Co, y.size(3)});
}

// The adjoint of a conv: zero-insert the input by the stride, pad by k−1−p, then a stride-1 conv with
// the kernel flipped and its channel roles swapped.
Tensor conv_transpose2d_composed(const Tensor& x, const Tensor& weight, const Tensor& bias, int stride, int padding) {
  const index_t k = weight.size(2);
  auto tap = [&](index_t kh, index_t kw) {
    Tensor t = slice(slice(weight, 2, k - 1 - kh, k - kh), 3, k - 1 - kw, k - kw);  // [Ci, Co, 1, 1]
    return transpose(reshape(t, Shape{weight.size(0), weight.size(1)}), 0, 1);      // [Co, Ci]
  };
  const int q = static_cast<int>(k) - 1 - padding;
  return conv_composed(dilate(x, stride), tap, bias, k, k, ConvParams{1, 1, q, q, 1, 1});
}

Tensor gru_composed(const Tensor& x, const Tensor& h0, const Tensor& w_ih, const Tensor& w_hh, const Tensor& b_ih,
                    const Tensor& b_hh) {
  const index_t N = x.size(0), T = x.size(1), I = x.size(2), Hd = w_hh.size(1);
  Tensor h = h0;
  std::vector<Tensor> steps;
  for (index_t t = 0; t < T; ++t) {
    Tensor xt = reshape(slice(x, 1, t, t + 1), Shape{N, I});
    Tensor gi = linear(xt, w_ih, b_ih), gh = linear(h, w_hh, b_hh);
    Tensor r = sigmoid(add(slice(gi, 1, 0, Hd), slice(gh, 1, 0, Hd)));
    Tensor z = sigmoid(add(slice(gi, 1, Hd, 2 * Hd), slice(gh, 1, Hd, 2 * Hd)));
    Tensor n = choreo::tanh(add(slice(gi, 1, 2 * Hd, 3 * Hd), mul(r, slice(gh, 1, 2 * Hd, 3 * Hd))));
    h = add(mul(add_scalar(neg(z), 1), n), mul(z, h));
    steps.push_back(reshape(h, Shape{N, 1, Hd}));
  }
  return concat(steps, 1);
}

Tensor lstm_composed(const Tensor& x, const Tensor& h0, const Tensor& c0, const Tensor& w_ih, const Tensor& w_hh,
                     const Tensor& b_ih, const Tensor& b_hh, const Tensor& peephole, bool reverse) {
  const index_t N = x.size(0), T = x.size(1), I = x.size(2), Hd = w_hh.size(1);
  Tensor h = h0.defined() ? h0 : Tensor::zeros({N, Hd});
  Tensor c = c0.defined() ? c0 : Tensor::zeros({N, Hd});
  auto gate = [Hd](const Tensor& a, index_t k) { return slice(a, 1, k * Hd, (k + 1) * Hd); };
  auto peep = [&](index_t k, const Tensor& state) { return mul(slice(peephole, 0, k * Hd, (k + 1) * Hd), state); };
  std::vector<Tensor> steps(static_cast<size_t>(T));
  for (index_t s = 0; s < T; ++s) {
    const index_t t = reverse ? T - 1 - s : s;
    Tensor xt = reshape(slice(x, 1, t, t + 1), Shape{N, I});
    Tensor a = add(linear(xt, w_ih, b_ih), linear(h, w_hh, b_hh));
    Tensor ai = gate(a, 0), af = gate(a, 1);
    if (peephole.defined()) ai = add(ai, peep(0, c)), af = add(af, peep(1, c));
    Tensor i = sigmoid(ai), f = sigmoid(af), g = choreo::tanh(gate(a, 2));
    c = add(mul(f, c), mul(i, g));
    Tensor ao = gate(a, 3);
    if (peephole.defined()) ao = add(ao, peep(2, c));
    h = mul(sigmoid(ao), choreo::tanh(c));
    steps[static_cast<size_t>(t)] = reshape(h, Shape{N, 1, Hd});
  }
  return concat(steps, 1);
}

}  // namespace choreo::opcases
