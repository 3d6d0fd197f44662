// The checks behind the op-case table's modes (see op_cases.h): drawing a row's inputs, comparing
// values, and running a row's fast kernels against its references or its op against its composition.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <stdexcept>

#include "benchmarks/op_cases.h"

namespace choreo::opcases {
namespace {

// FNV-1a: a row's inputs depend on its name, not on its place in the table.
std::uint64_t name_hash(const std::string& s) {
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
  return h;
}

std::string input_name(const OpCase& row, size_t k) {
  return row.inputs[k].name.empty() ? "input " + std::to_string(k) : row.inputs[k].name;
}

Tensor random_normal(const Shape& s, Generator& gen, real stddev = 1) {
  Tensor t = Tensor::empty(s);
  fill_normal(t, 0, stddev, gen);
  return t;
}

std::vector<Tensor> draw_inputs(const OpCase& row, Generator& gen, const std::vector<Shape>& shapes) {
  if (!shapes.empty() && shapes.size() != row.inputs.size())
    throw std::invalid_argument(row.name + ": " + std::to_string(shapes.size()) + " shapes for " +
                                std::to_string(row.inputs.size()) + " inputs");
  std::vector<Tensor> xs;
  for (size_t k = 0; k < row.inputs.size(); ++k) {
    Tensor t = Tensor::empty(shapes.empty() ? row.inputs[k].shape : shapes[k]);
    row.inputs[k].fill(t, gen);
    xs.push_back(t);
  }
  if (row.relate) row.relate(xs, gen);
  return xs;
}

Tensor sum_of(const Tensor& a, const Tensor& b) {
  Tensor s = Tensor::empty(a.shape());
  for (index_t i = 0; i < a.numel(); ++i) s.data()[i] = a.data()[i] + b.data()[i];
  return s;
}

std::string compare_tensors(const std::string& what, const Tensor& got, const Tensor& want, double tol) {
  if (!(got.shape() == want.shape())) return what + ": shape " + got.shape().str() + " vs " + want.shape().str();
  return compare_values(what, got.data(), want.data(), want.numel(), tol);
}

}  // namespace

std::vector<Tensor> make_inputs(const OpCase& row, std::uint64_t seed, const std::vector<Shape>& shapes) {
  Generator gen(seed ^ name_hash(row.name));
  return draw_inputs(row, gen, shapes);
}

std::string compare_values(const std::string& what, const real* got, const real* want, index_t n, double tol) {
  double scale = 0, worst = 0;
  index_t at = 0;
  for (index_t i = 0; i < n; ++i) scale = std::max(scale, std::abs(double(want[i])));
  if (scale == 0) return what + ": the reference is all zeros, so agreeing with it proves nothing";
  if (tol == 0) {
    if (std::memcmp(got, want, static_cast<size_t>(n) * sizeof(real)) == 0) return "";
    while (std::memcmp(got + at, want + at, sizeof(real)) == 0) ++at;
    worst = std::abs(double(got[at]) - double(want[at]));
  } else {
    for (index_t i = 0; i < n; ++i) {
      const double d = std::abs(double(got[i]) - double(want[i]));
      if (!(d <= worst)) worst = d, at = i;  // NaN-safe: a NaN difference is always the worst
    }
    if (worst <= tol * scale) return "";
  }
  char buf[240];
  std::snprintf(buf, sizeof buf, "%s: max |diff| %.3g at %lld (got %.6g, want %.6g; scale %.3g, tol %.1g%s)",
                what.c_str(), worst, static_cast<long long>(at), double(got[at]), double(want[at]), scale, tol,
                tol == 0 ? ", bit-identical asked" : "");
  return buf;
}

std::string join_failures(const std::string& a, const std::string& b) {
  if (a.empty()) return b;
  if (b.empty()) return a;
  return a + "; " + b;
}

KernelRun make_kernel_run(const OpCase& row, std::uint64_t seed, const std::vector<Shape>& shapes) {
  const Kernels& k = row.kernels;
  if (!k.defined()) throw std::invalid_argument(row.name + ": the row has no kernels");
  if (row.inputs.size() > static_cast<size_t>(kMaxInputs))
    throw std::invalid_argument(row.name + ": more than " + std::to_string(kMaxInputs) + " inputs");
  Generator gen(seed ^ name_hash(row.name));
  KernelRun r;
  r.inputs = draw_inputs(row, gen, shapes);
  KernelBuffers& b = r.buffers;
  b.n = static_cast<int>(r.inputs.size());
  for (size_t i = 0; i < r.inputs.size(); ++i) {
    b.shape[i] = r.inputs[i].shape();
    b.in[i] = r.inputs[i].data();
    r.grads.push_back(row.inputs[i].wants_grad ? Tensor::zeros(b.shape[i]) : Tensor());
    b.grad[i] = r.grads[i].defined() ? r.grads[i].data() : nullptr;
  }
  r.out = Tensor::zeros(k.out_shape(b));
  r.dout = random_normal(r.out.shape(), gen);
  b.out = r.out.data();
  b.dout = r.dout.data();
  const index_t ns = k.state_size ? k.state_size(b) : 0;
  if (ns > 0) {
    r.state = Tensor::zeros({ns});
    b.state = r.state.data();
  }
  return r;
}

std::string check_kernels(const OpCase& row, bool with_backward, std::uint64_t seed) {
  const Kernels& k = row.kernels;
  KernelRun ref = make_kernel_run(row, seed), fast = make_kernel_run(row, seed);
  if (k.unsupported) {
    const std::string why = k.unsupported(fast.buffers);
    if (!why.empty()) return why;
  }
  const double tf = row.tol.kernel_forward, tb = row.tol.kernel_backward;
  const bool both_keep_state = k.state == KernelState::cache || k.state == KernelState::extra_output;
  KernelBuffers rb = ref.buffers, fb = fast.buffers;
  if (!both_keep_state) rb.state = fb.state = nullptr;  // saved_input: first the forward that saves nothing

  k.forward_ref(rb);
  k.forward(fb);
  std::string err = compare_tensors("forward", fast.out, ref.out, tf);
  if (both_keep_state && ref.state.defined())
    err = join_failures(err, compare_tensors(k.state == KernelState::cache ? "forward cache" : "forward extra output",
                                             fast.state, ref.state, tf));
  auto forward_again = [&](real* state, bool relu) {
    Tensor y = Tensor::full(fast.out.shape(), real(-7));  // garbage: the forward must write every value
    KernelBuffers b = fb;
    b.out = y.data(), b.state = state, b.relu = relu;
    k.forward(b);
    return y;
  };
  if (k.state == KernelState::extra_output && fast.state.defined())
    err = join_failures(
        err, compare_tensors("forward without its extra output", forward_again(nullptr, false), fast.out, 0));
  const bool saves_input = k.state == KernelState::saved_input && fast.state.defined();
  if (saves_input)  // fills fast.state for the backward below
    err = join_failures(
        err, compare_tensors("forward that saves its input", forward_again(fast.state.data(), false), fast.out, 0));
  if (k.fuses_relu) {
    Tensor want = ref.out.clone();
    index_t negatives = 0;
    for (index_t i = 0; i < want.numel(); ++i) {
      negatives += want.data()[i] < 0;
      want.data()[i] = std::max(want.data()[i], real(0));
    }
    if (negatives == 0) err = join_failures(err, "no negative reference output: the fused ReLU goes unchecked");
    err = join_failures(err, compare_tensors("forward with the fused ReLU", forward_again(nullptr, true), want, tf));
  }
  if (!with_backward) return err;

  // The reference adds into zeros; the fast backward into random values, which it must keep.
  k.backward_ref(rb);
  Generator gen(seed + 1);
  std::vector<Tensor> prefill(fast.grads.size());
  auto prefill_grads = [&] {
    for (size_t i = 0; i < prefill.size(); ++i)
      if (fast.grads[i].defined())
        std::memcpy(fast.grads[i].data(), prefill[i].data(), sizeof(real) * static_cast<size_t>(prefill[i].numel()));
  };
  auto compare_grads = [&](const std::string& how) {
    std::string e;
    for (size_t i = 0; i < prefill.size(); ++i)
      if (fast.grads[i].defined())
        e = join_failures(
            e, compare_tensors("d" + input_name(row, i) + how, fast.grads[i], sum_of(prefill[i], ref.grads[i]), tb));
    return e;
  };
  for (size_t i = 0; i < prefill.size(); ++i)
    if (fast.grads[i].defined()) prefill[i] = random_normal(fast.grads[i].shape(), gen, real(0.1));
  prefill_grads();
  k.backward(fb);
  err = join_failures(err, compare_grads(""));

  if (k.overwrites_dinp && fast.grads[0].defined()) {
    Tensor d = Tensor::full(fast.grads[0].shape(), std::numeric_limits<real>::quiet_NaN());
    KernelBuffers b = fb;
    b.grad = {};
    b.grad[0] = d.data(), b.overwrite_dinp = true;
    k.backward(b);
    err = join_failures(err, compare_tensors("d" + input_name(row, 0) + " written over NaNs", d, ref.grads[0], tb));
  }
  if (saves_input) {  // from what the forward saved, given a wrong input 0
    Tensor wrong = Tensor::zeros(fast.inputs[0].shape());
    KernelBuffers b = fb;
    b.in[0] = wrong.data(), b.state = fast.state.data();
    prefill_grads();
    k.backward(b);
    err = join_failures(err, compare_grads(" from the saved input"));
  }
  return err;
}

std::string check_composed(const OpCase& row, std::uint64_t seed) {
  const std::vector<Tensor> inputs = make_inputs(row, seed);
  struct Run {
    Tensor out;
    std::vector<Tensor> grads;
  };
  // Fresh leaves of the same values for each path, and the same upstream gradient.
  auto run = [&](const OpFn& f) {
    std::vector<Tensor> xs;
    for (const Tensor& x : inputs) {
      Tensor c = x.detach();
      c.set_requires_grad(true);
      xs.push_back(c);
    }
    Tensor out = f(xs);
    Generator gen(seed + 1);
    out.backward(random_normal(out.shape(), gen));
    Run r{out.detach(), {}};
    for (const Tensor& x : xs) r.grads.push_back(x.grad_tensor());
    return r;
  };
  const Run fused = run(row.op), composed = run(row.composed);
  const double tol = row.tol.composed;
  std::string err = compare_tensors("output " + fused.out.shape().str(), fused.out, composed.out, tol);
  for (size_t i = 0; i < inputs.size(); ++i)
    err = join_failures(err, compare_tensors("d" + input_name(row, i), fused.grads[i], composed.grads[i], tol));
  return err;
}

}  // namespace choreo::opcases
