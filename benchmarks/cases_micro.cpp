// Micro cases: the heavy kernels of core/kernels.h at the ChoreoNet sizes (peers/torch_ref/micro.py and
// the U-Net's largest level), each validated against its plain reference kernel before it is timed.
//
//   conv2d_fwd / _fwd_bwd           Conv2d 32→32 3×3 pad 1, x [48, 32, 192, 96]
//   conv_transpose2d_fwd / _fwd_bwd ConvTranspose2d 32→32 2×2 stride 2, x [48, 32, 96, 48] (U-Net top level)
//   max_pool2d_fwd / _fwd_bwd       MaxPool2d 2, x [48, 32, 192, 96] (U-Net top level)
//   conv1d_fwd / _fwd_bwd           Conv1d 64→64 k5 pad 2, x [8, 64, 1000]
//   gru_fwd / _fwd_bwd              GRU(192→64), 60 steps, batch 8
//   geodesic_fwd_bwd                geodesic loss (sum), 48×192×24 quaternions
//
// Each case is a "bench ..." row of the op-case table (op_cases.h): validation is that table's kernel
// check on the row — the one the tests run, with the same tolerances — and the timed work is the
// row's fast kernels, at the row's shapes or the larger batch given here. Convolutions are validated
// on a smaller batch at the same spatial size (the reference is a plain double-accumulating loop,
// seconds per sample); everything else at full size.
//
// fwd+bwd computes every gradient torch's micro.py does (input, weight, bias) from a fixed upstream
// gradient; gradient buffers are zeroed inside the timed region (the kernels add into them), except
// the conv input gradient, which the conv kernels write (overwrite_dinp: what the conv op does when
// the input's gradient is fresh, and what PyTorch does after x.grad = None).
// FLOPs follow torch_ref/flops.py: forward = 2·MACs, forward+backward = 3 × forward.
#include <algorithm>
#include <memory>
#include <string>

#include "benchmarks/harness.h"
#include "benchmarks/op_cases.h"
#include "core/kernels.h"
#include "core/kernels_direct.h"

namespace choreo::bench {
namespace {

struct MicroState {
  opcases::KernelRun run;
  opcases::KernelBuffers forward, backward;  // forward keeps no state unless backward reads it
};

// Registers `name`_fwd (unless fwd_bwd_only) and `name`_fwd_bwd for the op-case row `row_name`,
// timed at `timed_shapes` (empty: the row's own).
void register_micro(const std::string& name, const std::string& shapes, const std::string& row_name,
                    const std::vector<Shape>& timed_shapes, double forward_flops, bool fwd_bwd_only = false) {
  const opcases::OpCase& row = opcases::find_op_case(row_name);
  const opcases::Kernels& k = row.kernels;
  for (bool bwd : {false, true}) {
    if (!bwd && fwd_bwd_only) continue;
    auto st = std::make_shared<MicroState>();
    Case c;
    c.name = name + (bwd ? "_fwd_bwd" : "_fwd");
    c.shapes = shapes;
    c.flops = (bwd ? 3 : 1) * forward_flops;
    c.setup = [st, &row, &k, timed_shapes, bwd](const Context& ctx) {
      st->run = opcases::make_kernel_run(row, ctx.seed, timed_shapes);
      st->backward = st->run.buffers;
      st->backward.overwrite_dinp = k.overwrites_dinp;
      st->forward = st->run.buffers;
      if (!(bwd && k.state == opcases::KernelState::cache)) st->forward.state = nullptr;
    };
    c.validate = [&row, bwd] { return opcases::check_kernels(row, bwd); };
    c.run = [st, &k, bwd] {
      k.forward(st->forward);
      if (!bwd) return;
      const opcases::KernelBuffers& b = st->backward;
      for (int i = b.overwrite_dinp ? 1 : 0; i < b.n; ++i)
        if (b.grad[i]) std::fill(b.grad[i], b.grad[i] + b.shape[i].numel(), real(0));
      k.backward(b);
    };
    c.teardown = [st] { *st = MicroState(); };
    registry().push_back(std::move(c));
  }
}

// Registers every micro case in the order `choreo bench --list` shows them.
struct RegisterMicro {
  RegisterMicro() {
    const std::vector<Shape> conv2d_timed = {{48, 32, 192, 96}, {32, 32, 3, 3}, {32}};
    const double conv2d_flops = 2.0 * 48 * 192 * 96 * 32 * 32 * 9, conv1d_flops = 2.0 * 8 * 1000 * 64 * 64 * 5;
    register_micro("conv2d", "x 48x32x192x96, w 32x32x3x3 pad 1", "bench conv2d", conv2d_timed, conv2d_flops);
    if (kernels::conv_direct_ok(kernels::conv2d_geom(48, 32, 192, 96, 32, 3, 3, 1, 1))) {
      // the direct AVX-512 kernels on their own
      register_micro("conv2d_direct", "x 48x32x192x96, w 32x32x3x3 pad 1", "bench conv2d_direct", conv2d_timed,
                     conv2d_flops);
      register_micro("conv1d_direct", "x 8x64x1000, w 64x64x5 pad 2", "bench conv1d_direct", {}, conv1d_flops);
    }
    register_micro("conv_transpose2d", "x 48x32x96x48, w 32x32x2x2 s2", "bench conv_transpose2d",
                   {{48, 32, 96, 48}, {32, 32, 2, 2}, {32}}, 2.0 * 48 * 32 * 96 * 48 * 32 * 4);
    register_micro("max_pool2d", "x 48x32x192x96, k2 s2", "bench max_pool2d", {}, 0);
    register_micro("conv1d", "x 8x64x1000, w 64x64x5 pad 2", "bench conv1d", {}, conv1d_flops);
    register_micro("gru", "GRU(192->64), x 8x60x192", "bench gru", {}, 2.0 * 8 * 60 * 3 * 64 * (192 + 64));
    register_micro("geodesic", "pred, target 48x192x24x4, sum", "bench geodesic", {}, 0, /*fwd_bwd_only=*/true);
  }
} register_micro_cases;

}  // namespace
}  // namespace choreo::bench
