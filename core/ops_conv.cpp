// conv1d, conv2d, conv_transpose2d and max_pool2d as autograd ops: shape checks, then the kernels of
// core/kernels.h (kernels_conv.cpp) for both directions. conv1d and conv2d may fuse a ReLU (args.relu).
#include <stdexcept>
#include <string>

#include "core/alloc.h"

#include "core/autograd.h"
#include "core/kernels.h"
#include "core/ops.h"
#include "core/ops_util.h"

namespace choreo {
namespace {

void check_bias(const char* op, const Tensor& bias, index_t Co, const Tensor& weight) {
  if (bias.defined() && (bias.dim() != 1 || bias.size(0) != Co))
    throw std::invalid_argument(std::string(op) + ": bias " + bias.shape().str() + " vs weight " +
                                weight.shape().str() + " (need [" + std::to_string(Co) + "])");
}

NodeInputs edges(const Tensor& x, const Tensor& w, const Tensor& b) {
  NodeInputs v{x, w};
  if (b.defined()) v.push_back(b);
  return v;
}

const real* data_or_null(const Tensor& t) { return t.defined() ? t.data() : nullptr; }

void check_output(const char* op, const kernels::ConvGeom& g, const Tensor& x, const Tensor& w) {
  if (g.Ho <= 0 || g.Wo <= 0)
    throw std::invalid_argument(std::string(op) + ": input " + x.shape().str() + " is too small for weight " +
                                w.shape().str() + " with this stride/padding/dilation");
}

// The gradient at a fused ReLU's input: out.grad where the output is positive, else 0 (y > 0 iff
// the pre-activation was, so the output itself is the mask). Masked in place when out.grad is
// dropped after this rule anyway (one stream less than writing a copy); at the walk's root — where
// out.grad is the caller's seed — into a per-thread scratch that only grows.
const real* relu_masked_grad(TensorImpl& o) {
  thread_local Buffer tl_masked;
  const index_t n = o.shape.numel();
  real* dz = grad_is_scratch(o) ? o.grad.data() : detail::grow_scratch(tl_masked, n);
  const real* go = o.grad.data();
  const real* y = o.data.data();
  // go · (0 or 1), exactly relu()'s rule (and branch-free, so it vectorises: the mask is random).
  detail::parallel_for(n > detail::kParallelMin, n, [&](index_t i) { dz[i] = go[i] * (y[i] > 0 ? real(1) : real(0)); });
  return dz;
}

}  // namespace

Tensor conv1d(const Tensor& x, const Tensor& weight, const Tensor& bias, Conv1dArgs a) {
  if (x.dim() != 3 || weight.dim() != 3 || x.size(1) != weight.size(1))
    throw std::invalid_argument("conv1d: input " + x.shape().str() + " vs weight " + weight.shape().str() +
                                " (need [N, Ci, L] and [Co, Ci, K])");
  if (a.stride < 1 || a.padding < 0 || a.dilation < 1)
    throw std::invalid_argument("conv1d: need stride >= 1, padding >= 0, dilation >= 1");
  check_bias("conv1d", bias, weight.size(0), weight);
  const kernels::ConvGeom g =
      kernels::conv1d_geom(x.size(0), x.size(1), x.size(2), weight.size(0), weight.size(2), a.stride, a.padding,
                           a.dilation);
  check_output("conv1d", g, x, weight);
  Tensor out = Tensor::empty({g.N, g.Co, g.Wo});
  // Saves the input and weight (the columns are recomputed in backward rather than kept), plus what
  // the kernel asks to keep (a strided conv's phases); a fused ReLU's mask is the output itself.
  // Rule, with G = out.grad (masked by y > 0 first when a ReLU is fused) and l = lo·s − p + k·d:
  //   out[n, co, lo] = b[co] + Σ_{ci,k} w[co, ci, k] · x[n, ci, l]
  //   dx[n, ci, l]   += Σ_{co,k} G[n, co, lo] · w[co, ci, k]   (G scattered back through each tap)
  //   dw[co, ci, k]  += Σ_{n,lo} G[n, co, lo] · x[n, ci, l]
  //   db[co]         += Σ_{n,lo} G[n, co, lo]
  Buffer saved(needs_grad({&x, &weight, &bias}) ? kernels::conv2d_saved_size(g) : 0);
  kernels::conv1d_forward(out.data(), x.data(), weight.data(), data_or_null(bias), g, a.relu,
                          saved.size() ? saved.data() : nullptr);
  const bool relu = a.relu;
  return record(out, relu ? "conv1d_relu" : "conv1d", edges(x, weight, bias),
                [x, weight, bias, g, relu, saved = std::move(saved)](TensorImpl& o) {
                  const real* dout = relu ? relu_masked_grad(o) : o.grad.data();
                  const GradSlot dx = grad_slot(x);
                  kernels::conv1d_backward(dx.data, grad_of(weight), grad_of(bias), dout, x.data(), weight.data(), g,
                                           dx.fresh, saved.size() ? saved.data() : nullptr);
                });
}

Tensor conv2d(const Tensor& x, const Tensor& weight, const Tensor& bias, Conv2dArgs a) {
  if (x.dim() != 4 || weight.dim() != 4 || x.size(1) != weight.size(1))
    throw std::invalid_argument("conv2d: input " + x.shape().str() + " vs weight " + weight.shape().str() +
                                " (need [N, Ci, H, W] and [Co, Ci, KH, KW])");
  if (a.stride < 1 || a.padding < 0) throw std::invalid_argument("conv2d: need stride >= 1, padding >= 0");
  check_bias("conv2d", bias, weight.size(0), weight);
  const kernels::ConvGeom g = kernels::conv2d_geom(x.size(0), x.size(1), x.size(2), x.size(3), weight.size(0),
                                                   weight.size(2), weight.size(3), a.stride, a.padding);
  check_output("conv2d", g, x, weight);
  Tensor out = Tensor::empty({g.N, g.Co, g.Ho, g.Wo});
  kernels::conv2d_forward(out.data(), x.data(), weight.data(), data_or_null(bias), g, a.relu);
  // Saves the input and weight (the columns are recomputed in backward rather than kept); a fused
  // ReLU's mask is the output itself. Rule, with G = out.grad (masked by y > 0 first when a ReLU is
  // fused), ih = oh·s − p + kh and iw = ow·s − p + kw:
  //   out[n, co, oh, ow]  = b[co] + Σ_{ci,kh,kw} w[co, ci, kh, kw] · x[n, ci, ih, iw]
  //   dx[n, ci, ih, iw]  += Σ_{co,kh,kw} G[n, co, oh, ow] · w[co, ci, kh, kw]   (a transposed conv of G)
  //   dw[co, ci, kh, kw] += Σ_{n,oh,ow} G[n, co, oh, ow] · x[n, ci, ih, iw]
  //   db[co]             += Σ_{n,oh,ow} G[n, co, oh, ow]
  const bool relu = a.relu;
  return record(out, relu ? "conv2d_relu" : "conv2d", edges(x, weight, bias), [x, weight, bias, g, relu](TensorImpl& o) {
    const real* dout = relu ? relu_masked_grad(o) : o.grad.data();
    const GradSlot dx = grad_slot(x);
    kernels::conv2d_backward(dx.data, grad_of(weight), grad_of(bias), dout, x.data(), weight.data(), g, dx.fresh);
  });
}

Tensor conv_transpose2d(const Tensor& x, const Tensor& weight, const Tensor& bias, Conv2dArgs a) {
  if (x.dim() != 4 || weight.dim() != 4 || x.size(1) != weight.size(0))
    throw std::invalid_argument("conv_transpose2d: input " + x.shape().str() + " vs weight " +
                                weight.shape().str() + " (need [N, Ci, H, W] and [Ci, Co, KH, KW])");
  if (a.stride < 1 || a.padding < 0)
    throw std::invalid_argument("conv_transpose2d: need stride >= 1, padding >= 0");
  if (a.relu) throw std::invalid_argument("conv_transpose2d: a fused relu is not supported (apply relu())");
  check_bias("conv_transpose2d", bias, weight.size(1), weight);
  const kernels::ConvGeom g =
      kernels::conv_transpose2d_geom(x.size(0), x.size(1), x.size(2), x.size(3), weight.size(1), weight.size(2),
                                     weight.size(3), a.stride, a.padding);
  check_output("conv_transpose2d", g, x, weight);
  Tensor out = Tensor::empty({g.N, g.Co, g.Ho, g.Wo});
  kernels::conv_transpose2d_forward(out.data(), x.data(), weight.data(), data_or_null(bias), g);
  // Saves the input and weight. Rule: the adjoint of conv2d's input gradient. With G = out.grad,
  // oh = ih·s − p + kh and ow = iw·s − p + kw:
  //   out[n, co, oh, ow] += x[n, ci, ih, iw] · w[ci, co, kh, kw]  (+ b[co])
  //   dx[n, ci, ih, iw]  += Σ_{co,kh,kw} w[ci, co, kh, kw] · G[n, co, oh, ow]   (a conv2d of G)
  //   dw[ci, co, kh, kw] += Σ_{n,ih,iw} x[n, ci, ih, iw] · G[n, co, oh, ow]
  //   db[co]             += Σ_{n,oh,ow} G[n, co, oh, ow]
  return record(out, "conv_transpose2d", edges(x, weight, bias), [x, weight, bias, g](TensorImpl& o) {
    kernels::conv_transpose2d_backward(grad_of(x), grad_of(weight), grad_of(bias), o.grad.data(), x.data(),
                                       weight.data(), g);
  });
}

Tensor max_pool2d(const Tensor& x, int kernel, int stride) {
  if (stride == 0) stride = kernel;
  if (x.dim() != 4 || kernel < 1 || stride < 1 || x.size(2) < kernel || x.size(3) < kernel)
    throw std::invalid_argument("max_pool2d: input " + x.shape().str() + " with kernel " + std::to_string(kernel) +
                                " stride " + std::to_string(stride) + " (need [N, C, H, W] with H, W >= kernel)");
  const index_t N = x.size(0), C = x.size(1), H = x.size(2), W = x.size(3);
  Tensor out = Tensor::empty({N, C, (H - kernel) / stride + 1, (W - kernel) / stride + 1});
  kernels::max_pool2d_forward(out.data(), x.data(), N, C, H, W, kernel, stride);
  // Saves the input only: backward recomputes each window's argmax (no index tensor kept).
  // Rule: out = max over the window, so dx[argmax of window] += G[window] and every other input of
  // the window gets 0 (the first maximum in row-major window order, or the first NaN, as PyTorch).
  return record(out, "max_pool2d", {x}, [x, kernel, stride, N, C, H, W](TensorImpl& o) {
    if (real* gx = grad_of(x)) kernels::max_pool2d_backward(gx, o.grad.data(), x.data(), N, C, H, W, kernel, stride);
  });
}

}  // namespace choreo
