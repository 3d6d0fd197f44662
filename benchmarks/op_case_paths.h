// The heavy ops' second paths for the op-case table (op_cases.cpp): their fast kernels paired with the
// plain references of core/kernels.h on raw buffers, and the fused ops composed from primitive ops.
// Each Kernels value reads its geometry from the buffers' shapes, so one factory serves every row of
// its op; the input orders are those of the matching op in core/ops.h.
#pragma once
#include "benchmarks/op_cases.h"

namespace choreo::opcases {

// Convolution geometry beyond the shapes. A 1-d conv (x [N, Ci, L], weight [Co, Ci, K]) uses only the
// w fields; a 2-d one may pad H and W differently (the direct kernels' "same" padding of a 5×7 kernel).
struct ConvParams {
  int sh = 1, sw = 1, ph = 0, pw = 0, dh = 1, dw = 1;
};
enum class ConvPath {
  dispatch,   // conv1d_forward / conv2d_forward: whatever kernel the op itself would run
  direct,     // the direct AVX-512 kernels called on their own (the row fails where they do not apply)
  polyphase,  // dispatch, for a strided conv1d the polyphase split must take (checked)
};
// x [N, Ci, (H,) W], weight [Co, Ci, (KH,) KW], bias [Co] (an optional third input)
Kernels conv_kernels(ConvParams p, ConvPath path);
// x [N, Ci, H, W], weight [Ci, Co, K, K], bias [Co] (optional)
Kernels conv_transpose2d_kernels(int stride, int padding);
Kernels max_pool2d_kernels(int kernel, int stride);  // x [N, C, H, W]
Kernels linear_kernels();                            // x [..., I], weight [O, I], bias [O] (optional)
Kernels matmul_kernels();                            // [(B,) M, K] x [(B,) K, Nc]
// x [N, T, I], h0 [N, Hd] (if with_h0), w_ih [3Hd, I], w_hh [3Hd, Hd], b_ih, b_hh [3Hd] (if with_biases)
Kernels gru_kernels(bool with_h0, bool with_biases);
// x [N, T, I], w_ih [4Hd, I], w_hh [4Hd, Hd], b_ih, b_hh [4Hd], peephole [3Hd] (if with_peephole);
// zero initial state (the table's kernel buffers hold at most six inputs)
Kernels lstm_kernels(bool with_peephole, bool reverse);
// pred, target [..., 4] -> the summed angle (a scalar), per-quaternion angles as the extra output
Kernels geodesic_kernels();

// Composed references, on the inputs of the matching op.
Tensor conv2d_composed(const Tensor& x, const Tensor& weight, const Tensor& bias, int stride, int padding);
Tensor conv1d_composed(const Tensor& x, const Tensor& weight, const Tensor& bias, int stride, int padding,
                       int dilation);
Tensor conv_transpose2d_composed(const Tensor& x, const Tensor& weight, const Tensor& bias, int stride, int padding);
// PyTorch's GRU equations one step at a time.
Tensor gru_composed(const Tensor& x, const Tensor& h0, const Tensor& w_ih, const Tensor& w_hh, const Tensor& b_ih,
                    const Tensor& b_hh);
// The LSTM's equations (core/ops.h) one step at a time; undefined h0, c0, biases, peephole as in lstm.
Tensor lstm_composed(const Tensor& x, const Tensor& h0, const Tensor& c0, const Tensor& w_ih, const Tensor& w_hh,
                     const Tensor& b_ih, const Tensor& b_hh, const Tensor& peephole, bool reverse);

}  // namespace choreo::opcases
