// The table of op cases and the checks that run its rows. A row is one op of core/ops.h at one set of
// input shapes: how its inputs are drawn, the op itself, and for the heavy ops their fast kernel and
// plain reference on raw buffers (core/kernels.h) or the same op composed from primitive ops. One
// table feeds every mode:
//
//   mode          what it compares                                         where it runs
//   gradcheck     the op's gradients with central differences              tests/gradcheck (double)
//   composed      a fused op with the same op built from primitives        tests/gradcheck (double)
//   kernel        the fast kernel with its reference, forward and backward tests/core (float)
//   determinism   the op at 1 and 2 threads, bit for bit                   tests/core (float)
//   bench         the validation of a `choreo bench` micro case            benchmarks/cases_micro.cpp
//
// The rows are in op_cases.cpp (how to add one is at its top), the heavy ops' kernel pairs and
// composed references in op_case_paths.cpp, the checks in op_case_checks.cpp. These files are built
// twice — choreo_op_cases (float) and choreo_op_cases64 (double, for the gradient checks) — and live
// beside the benchmarks because `choreo bench` validates its kernels through them.
#pragma once
#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/rng.h"
#include "core/tensor.h"

namespace choreo::opcases {

using OpFn = std::function<Tensor(const std::vector<Tensor>&)>;

// The modes a row runs in (a bit set).
enum Mode : unsigned {
  kGradcheck = 1u << 0,
  kComposed = 1u << 1,
  kKernel = 1u << 2,
  kDeterminism = 1u << 3,
  kBench = 1u << 4,
};

// One input of a row: its shape and how its values are drawn.
struct Input {
  Shape shape;
  std::function<void(Tensor&, Generator&)> fill;  // overwrites every value of a tensor of `shape`
  std::string name;                               // names it in failure messages; "" = "input k"
  bool wants_grad = true;                         // false: a constant (the benchmark's geodesic target)
};
Input normal(const Shape& s, double scale = 1);       // N(0, scale²)
Input uniform(const Shape& s, double lo, double hi);  // U[lo, hi)
// N(0, scale²) pushed `margin` further from 0, so central differences stay clear of a kink at 0.
Input away_from_zero(const Shape& s, double margin, double scale = 1);
Input distinct(const Shape& s);          // a shuffled ramp: no two values within 0.1 (pooling ties)
Input unit_quaternions(const Shape& s);  // [..., 4] rows of norm 1

// Finite-difference gradient check: step and the bound atol + rtol·max(|analytic|, |numeric|).
struct FiniteDifference {
  double eps = 1e-6, atol = 1e-7, rtol = 1e-5;
};

// Per-mode tolerances of a row. The kernel ones bound max |fast − reference| / max |reference| in the
// float build, where the reference accumulates in double: they are what float rounding over the
// row's sums allows. 0 asks for bit-identical results. Determinism is always bit for bit.
struct Tolerance {
  FiniteDifference gradcheck;
  double kernel_forward = 2e-5;  // float accumulation over a few hundred terms
  double kernel_backward = 2e-5;
  double composed = 1e-10;  // double build: the same sums in another order
};

// ---- raw kernels ------------------------------------------------------------------------------------
constexpr int kMaxInputs = 6;

// The buffers of one raw-kernel call, in the row's input order.
struct KernelBuffers {
  int n = 0;  // number of inputs
  std::array<Shape, kMaxInputs> shape;
  std::array<const real*, kMaxInputs> in{};
  real* out = nullptr;
  real* state = nullptr;                 // Kernels::state_size reals (see KernelState) or nullptr
  const real* dout = nullptr;            // backward: the upstream gradient, of out's shape
  std::array<real*, kMaxInputs> grad{};  // backward ADDS into these; nullptr = not wanted
  bool relu = false;                     // forward: fuse a ReLU (Kernels::fuses_relu)
  bool overwrite_dinp = false;           // backward: write grad[0] instead of adding (Kernels::overwrites_dinp)
};
using KernelFn = std::function<void(const KernelBuffers&)>;

// What `state` holds for a row's kernels.
enum class KernelState {
  none,
  cache,         // forward writes what backward reads (the GRU's gates); both paths fill it, compared
  extra_output,  // forward may also write it (the geodesic's per-quaternion angles); compared
  saved_input,   // the fast forward may save it so the fast backward need not read input 0 (the
                 // strided conv1d's phases); the reference has none
};

struct Kernels {
  KernelFn forward, backward;          // the fast path
  KernelFn forward_ref, backward_ref;  // the plain reference (core/kernels_ref.cpp)
  std::function<Shape(const KernelBuffers&)> out_shape;
  std::function<index_t(const KernelBuffers&)> state_size;  // unset: no state
  KernelState state = KernelState::none;
  bool fuses_relu = false, overwrites_dinp = false;
  // "" if the fast path takes these shapes, else why not (a row meant for the direct kernels whose
  // geometry would quietly fall back to im2col). Unset: every shape.
  std::function<std::string(const KernelBuffers&)> unsupported;
  bool defined() const { return static_cast<bool>(forward); }
};

// ---- the table ----------------------------------------------------------------------------------------
struct OpCase {
  std::string name;  // unique; the tests are named after it
  unsigned modes = 0;
  std::vector<Input> inputs;
  // Redraws inputs that belong together (a prediction near its target), after each input's fill.
  std::function<void(std::vector<Tensor>&, Generator&)> relate;
  OpFn op;          // through core/ops.h: gradcheck, composed, determinism
  OpFn composed;    // the same op from primitive ops: composed
  Kernels kernels;  // kernel, bench
  Tolerance tol;
};

const std::vector<OpCase>& op_cases();
const OpCase& find_op_case(const std::string& name);  // throws std::invalid_argument if absent

// The row's inputs, drawn from `seed` and the row's name (so they do not depend on the row's place in
// the table). `shapes`, if given, replaces the row's shapes (the benchmark times a larger batch).
std::vector<Tensor> make_inputs(const OpCase& row, std::uint64_t seed, const std::vector<Shape>& shapes = {});

// Unit target quaternions and, for each, a prediction rotated from it by `angle` about a random axis,
// scaled by a random norm and alternating in sign (q and −q are the same rotation). [Q, 4] each.
void rotation_pairs(Tensor& pred, Tensor& target, double angle, Generator& gen);

// ---- the checks (op_case_checks.cpp) -------------------------------------------------------------------
// "" if max |got − want| ≤ tol · max |want| (tol 0: bit-identical, NaNs included), else one line
// naming what differs, where and by how much. A `want` of all zeros is a failure: it proves nothing.
std::string compare_values(const std::string& what, const real* got, const real* want, index_t n, double tol);
std::string join_failures(const std::string& a, const std::string& b);  // either may be ""

// What running one path of a row's kernels needs: inputs, output, state, upstream gradient and the
// gradients (undefined where an input wants none), with `buffers` pointing into them (state and
// gradients attached). Tensors share storage when copied, so the pointers stay valid.
struct KernelRun {
  std::vector<Tensor> inputs, grads;
  Tensor out, state, dout;
  KernelBuffers buffers;
};
KernelRun make_kernel_run(const OpCase& row, std::uint64_t seed, const std::vector<Shape>& shapes = {});

// The kernel and bench modes: the fast kernels against the reference on the row's inputs. Forward
// values (and the state of KernelState::cache / extra_output); the fused ReLU against
// relu(reference); the backward adding into random gradient buffers, writing dinp over NaNs when it
// can overwrite, and given what its forward saved instead of its input. "" or what differs.
std::string check_kernels(const OpCase& row, bool with_backward = true, std::uint64_t seed = 1234);

// The composed mode: op and composed on the same inputs and upstream gradient, values and every
// input's gradient within tol.composed. "" or what differs.
std::string check_composed(const OpCase& row, std::uint64_t seed);

}  // namespace choreo::opcases
