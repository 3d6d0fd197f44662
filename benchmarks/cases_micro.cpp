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
// fwd+bwd computes every gradient torch's micro.py does (input, weight, bias) from a fixed upstream
// gradient; gradient buffers are zeroed inside the timed region (the kernels add into them).
// FLOPs follow torch_ref/flops.py: forward = 2·MACs, forward+backward = 3 × forward.
// Convolutions are validated on a smaller batch at the same spatial size (the reference is a plain
// double-accumulating loop, seconds per sample); everything else at full size.
#include <algorithm>
#include <limits>
#include <memory>
#include <string>

#include "benchmarks/case_util.h"
#include "benchmarks/harness.h"
#include "core/kernels.h"
#include "core/kernels_direct.h"

namespace choreo::bench {
namespace {

using FwdFn = void (*)(real*, const real*, const real*, const real*, const kernels::ConvGeom&);
using BwdFn = void (*)(real*, real*, real*, const real*, const real*, const real*, const kernels::ConvGeom&);

// A fast kernel with its optional arguments off (fused ReLU, saved / pre-padded input), except that
// its backward writes dinp rather than adding into it — what the conv op does when the input's
// gradient buffer is fresh, and what PyTorch does after x.grad = None.
template <auto F>
void fwd_plain(real* out, const real* inp, const real* w, const real* b, const kernels::ConvGeom& g) {
  F(out, inp, w, b, g, false, nullptr);
}
template <auto F>
void bwd_fresh_dinp(real* dinp, real* dw, real* db, const real* dout, const real* inp, const real* w,
                    const kernels::ConvGeom& g) {
  F(dinp, dw, db, dout, inp, w, g, /*overwrite_dinp=*/true, nullptr);
}

struct ConvKernels {
  FwdFn fwd, fwd_ref;
  BwdFn bwd, bwd_ref;
  bool bwd_writes_dinp = false;  // bwd writes dinp (no zeroing needed) instead of adding into it
};

struct ConvState {
  kernels::ConvGeom g;
  Tensor x, w, b, out, dout, dx, dw, db;
  void build(const kernels::ConvGeom& geom, std::uint64_t seed) {
    g = geom;
    Generator gen(seed);
    x = randn({g.N, g.Ci, g.H, g.W}, gen);
    w = randn({g.Co * g.Ci * g.KH * g.KW}, gen, real(0.1));
    b = randn({g.Co}, gen, real(0.1));
    out = Tensor::zeros({g.N, g.Co, g.Ho, g.Wo});
    dout = randn({g.N, g.Co, g.Ho, g.Wo}, gen);
    dx = Tensor::zeros(x.shape());
    dw = Tensor::zeros(w.shape());
    db = Tensor::zeros(b.shape());
  }
};

// Runs fast and reference kernels at geometry gv and compares every output.
std::string validate_conv(const ConvKernels& k, const kernels::ConvGeom& gv, bool with_backward) {
  ConvState s;
  s.build(gv, 1234);
  Tensor ref_out = Tensor::zeros(s.out.shape());
  k.fwd(s.out.data(), s.x.data(), s.w.data(), s.b.data(), s.g);
  k.fwd_ref(ref_out.data(), s.x.data(), s.w.data(), s.b.data(), s.g);
  std::string err = compare("forward", s.out.data(), ref_out.data(), s.out.numel(), 1e-4);
  if (!with_backward) return err;
  Tensor rdx = Tensor::zeros(s.dx.shape()), rdw = Tensor::zeros(s.dw.shape()), rdb = Tensor::zeros(s.db.shape());
  if (k.bwd_writes_dinp)  // garbage in dinp: the kernel must write every element
    std::fill(s.dx.data(), s.dx.data() + s.dx.numel(), std::numeric_limits<real>::quiet_NaN());
  k.bwd(s.dx.data(), s.dw.data(), s.db.data(), s.dout.data(), s.x.data(), s.w.data(), s.g);
  k.bwd_ref(rdx.data(), rdw.data(), rdb.data(), s.dout.data(), s.x.data(), s.w.data(), s.g);
  err = both(err, compare("dinp", s.dx.data(), rdx.data(), rdx.numel(), 1e-4));
  err = both(err, compare("dweight", s.dw.data(), rdw.data(), rdw.numel(), 1e-4));
  return both(err, compare("dbias", s.db.data(), rdb.data(), rdb.numel(), 1e-4));
}

void register_conv(const std::string& name, const std::string& shapes, const ConvKernels& k,
                   const kernels::ConvGeom& g, const kernels::ConvGeom& gv, double macs) {
  for (bool bwd : {false, true}) {
    auto st = std::make_shared<ConvState>();
    Case c;
    c.name = name + (bwd ? "_fwd_bwd" : "_fwd");
    c.shapes = shapes;
    c.flops = (bwd ? 6 : 2) * macs;
    c.setup = [st, g](const Context& ctx) { st->build(g, ctx.seed); };
    c.validate = [k, gv, bwd] { return validate_conv(k, gv, bwd); };
    c.run = [st, k, bwd] {
      ConvState& s = *st;
      k.fwd(s.out.data(), s.x.data(), s.w.data(), s.b.data(), s.g);
      if (!bwd) return;
      if (!k.bwd_writes_dinp) zero(s.dx);
      zero(s.dw), zero(s.db);
      k.bwd(s.dx.data(), s.dw.data(), s.db.data(), s.dout.data(), s.x.data(), s.w.data(), s.g);
    };
    c.teardown = [st] { *st = ConvState(); };
    registry().push_back(std::move(c));
  }
}

// ---- max_pool2d -------------------------------------------------------------------------------------
struct PoolState {
  index_t N, C, H, W;
  Tensor x, out, dout, dx;
  void build(index_t n, index_t c, index_t h, index_t w, std::uint64_t seed) {
    N = n, C = c, H = h, W = w;
    Generator gen(seed);
    x = randn({N, C, H, W}, gen);
    out = Tensor::zeros({N, C, H / 2, W / 2});
    dout = randn(out.shape(), gen);
    dx = Tensor::zeros(x.shape());
  }
};

void register_pool() {
  const index_t N = 48, C = 32, H = 192, W = 96;
  for (bool bwd : {false, true}) {
    auto st = std::make_shared<PoolState>();
    Case c;
    c.name = bwd ? "max_pool2d_fwd_bwd" : "max_pool2d_fwd";
    c.shapes = "x 48x32x192x96, k2 s2";
    c.setup = [st](const Context& ctx) { st->build(N, C, H, W, ctx.seed); };
    c.validate = [st, bwd] {
      PoolState& s = *st;
      Tensor ro = Tensor::zeros(s.out.shape());
      kernels::max_pool2d_forward(s.out.data(), s.x.data(), s.N, s.C, s.H, s.W, 2, 2);
      kernels::max_pool2d_forward_ref(ro.data(), s.x.data(), s.N, s.C, s.H, s.W, 2, 2);
      std::string err = compare("forward", s.out.data(), ro.data(), ro.numel(), 0);
      if (!bwd) return err;
      Tensor rdx = Tensor::zeros(s.dx.shape());
      zero(s.dx);
      kernels::max_pool2d_backward(s.dx.data(), s.dout.data(), s.x.data(), s.N, s.C, s.H, s.W, 2, 2);
      kernels::max_pool2d_backward_ref(rdx.data(), s.dout.data(), s.x.data(), s.N, s.C, s.H, s.W, 2, 2);
      return both(err, compare("dinp", s.dx.data(), rdx.data(), rdx.numel(), 0));
    };
    c.run = [st, bwd] {
      PoolState& s = *st;
      kernels::max_pool2d_forward(s.out.data(), s.x.data(), s.N, s.C, s.H, s.W, 2, 2);
      if (!bwd) return;
      zero(s.dx);
      kernels::max_pool2d_backward(s.dx.data(), s.dout.data(), s.x.data(), s.N, s.C, s.H, s.W, 2, 2);
    };
    c.teardown = [st] { *st = PoolState(); };
    registry().push_back(std::move(c));
  }
}

// ---- GRU --------------------------------------------------------------------------------------------
struct GruState {
  index_t N = 8, T = 60, I = 192, Hd = 64;
  Tensor x, w_ih, w_hh, b_ih, b_hh, out, cache, dout, dx, dw_ih, dw_hh, db_ih, db_hh;
  void build(std::uint64_t seed) {
    Generator gen(seed);
    const real a = real(1.0 / 8.0);  // 1/√Hd, torch's init scale
    x = randn({N, T, I}, gen);
    w_ih = randn({3 * Hd, I}, gen, a), w_hh = randn({3 * Hd, Hd}, gen, a);
    b_ih = randn({3 * Hd}, gen, a), b_hh = randn({3 * Hd}, gen, a);
    out = Tensor::zeros({N, T, Hd});
    cache = Tensor::zeros({N, T, 4 * Hd});
    dout = randn(out.shape(), gen);
    dx = Tensor::zeros(x.shape());
    dw_ih = Tensor::zeros(w_ih.shape()), dw_hh = Tensor::zeros(w_hh.shape());
    db_ih = Tensor::zeros(b_ih.shape()), db_hh = Tensor::zeros(b_hh.shape());
  }
  void forward(bool train) {
    kernels::gru_forward(out.data(), train ? cache.data() : nullptr, x.data(), nullptr, w_ih.data(), w_hh.data(),
                         b_ih.data(), b_hh.data(), N, T, I, Hd);
  }
  void backward() {
    zero(dx), zero(dw_ih), zero(dw_hh), zero(db_ih), zero(db_hh);
    kernels::gru_backward(dx.data(), nullptr, dw_ih.data(), dw_hh.data(), db_ih.data(), db_hh.data(), dout.data(),
                          out.data(), cache.data(), x.data(), nullptr, w_ih.data(), w_hh.data(), N, T, I, Hd);
  }
};

void register_gru() {
  for (bool bwd : {false, true}) {
    auto st = std::make_shared<GruState>();
    Case c;
    c.name = bwd ? "gru_fwd_bwd" : "gru_fwd";
    c.shapes = "GRU(192->64), x 8x60x192";
    c.flops = (bwd ? 6.0 : 2.0) * 8 * 60 * 3 * 64 * (192 + 64);
    c.setup = [st](const Context& ctx) { st->build(ctx.seed); };
    c.validate = [st, bwd] {
      GruState& s = *st;
      Tensor ro = Tensor::zeros(s.out.shape()), rc = Tensor::zeros(s.cache.shape());
      s.forward(true);
      kernels::gru_forward_ref(ro.data(), rc.data(), s.x.data(), nullptr, s.w_ih.data(), s.w_hh.data(), s.b_ih.data(),
                               s.b_hh.data(), s.N, s.T, s.I, s.Hd);
      std::string err = compare("forward", s.out.data(), ro.data(), ro.numel(), 1e-5);
      if (!bwd) return err;
      s.backward();
      Tensor rdx = Tensor::zeros(s.dx.shape()), rwi = Tensor::zeros(s.dw_ih.shape()),
             rwh = Tensor::zeros(s.dw_hh.shape()), rbi = Tensor::zeros(s.db_ih.shape()),
             rbh = Tensor::zeros(s.db_hh.shape());
      kernels::gru_backward_ref(rdx.data(), nullptr, rwi.data(), rwh.data(), rbi.data(), rbh.data(), s.dout.data(),
                                ro.data(), rc.data(), s.x.data(), nullptr, s.w_ih.data(), s.w_hh.data(), s.N, s.T, s.I,
                                s.Hd);
      err = both(err, compare("dinp", s.dx.data(), rdx.data(), rdx.numel(), 1e-4));
      err = both(err, compare("dw_ih", s.dw_ih.data(), rwi.data(), rwi.numel(), 1e-4));
      err = both(err, compare("dw_hh", s.dw_hh.data(), rwh.data(), rwh.numel(), 1e-4));
      err = both(err, compare("db_ih", s.db_ih.data(), rbi.data(), rbi.numel(), 1e-4));
      return both(err, compare("db_hh", s.db_hh.data(), rbh.data(), rbh.numel(), 1e-4));
    };
    c.run = [st, bwd] {
      st->forward(bwd);
      if (bwd) st->backward();
    };
    c.teardown = [st] { *st = GruState(); };
    registry().push_back(std::move(c));
  }
}

// ---- geodesic loss ------------------------------------------------------------------------------------
struct GeoState {
  index_t Q = index_t(48) * 192 * 24;
  Tensor pred, target, dpred;
  double loss = 0;
  void build(std::uint64_t seed) {
    Generator gen(seed);
    pred = randn({Q, 4}, gen);
    target = randn({Q, 4}, gen);
    for (index_t q = 0; q < Q; ++q) {  // unit targets, as the loss assumes
      real* t = target.data() + 4 * q;
      const real n = std::sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2] + t[3] * t[3]);
      for (int i = 0; i < 4; ++i) t[i] /= n;
    }
    dpred = Tensor::zeros(pred.shape());
  }
};

void register_geodesic() {
  auto st = std::make_shared<GeoState>();
  Case c;
  c.name = "geodesic_fwd_bwd";
  c.shapes = "pred, target 48x192x24x4, sum";
  c.setup = [st](const Context& ctx) { st->build(ctx.seed); };
  c.validate = [st] {
    GeoState& s = *st;
    const double got = kernels::geodesic_forward(nullptr, s.pred.data(), s.target.data(), s.Q);
    const double want = kernels::geodesic_forward_ref(nullptr, s.pred.data(), s.target.data(), s.Q);
    const real g1 = static_cast<real>(got), w1 = static_cast<real>(want);
    std::string err = compare("loss", &g1, &w1, 1, 1e-5);
    Tensor rd = Tensor::zeros(s.dpred.shape());
    zero(s.dpred);
    kernels::geodesic_backward(s.dpred.data(), nullptr, 1, s.pred.data(), s.target.data(), s.Q);
    kernels::geodesic_backward_ref(rd.data(), nullptr, 1, s.pred.data(), s.target.data(), s.Q);
    return both(err, compare("dpred", s.dpred.data(), rd.data(), rd.numel(), 1e-4));
  };
  c.run = [st] {
    GeoState& s = *st;
    s.loss = kernels::geodesic_forward(nullptr, s.pred.data(), s.target.data(), s.Q);
    zero(s.dpred);
    kernels::geodesic_backward(s.dpred.data(), nullptr, 1, s.pred.data(), s.target.data(), s.Q);
  };
  c.teardown = [st] { *st = GeoState(); };
  registry().push_back(std::move(c));
}

// Registers every micro case in the order `choreo bench --list` shows them.
struct RegisterMicro {
  RegisterMicro() {
    using namespace kernels;
    const ConvKernels k2d{fwd_plain<conv2d_forward>, conv2d_forward_ref, bwd_fresh_dinp<conv2d_backward>, conv2d_backward_ref, true};
    register_conv("conv2d", "x 48x32x192x96, w 32x32x3x3 pad 1", k2d, conv2d_geom(48, 32, 192, 96, 32, 3, 3, 1, 1),
                  conv2d_geom(3, 32, 192, 96, 32, 3, 3, 1, 1), 48.0 * 192 * 96 * 32 * 32 * 9);
    if (conv_direct_ok(conv2d_geom(48, 32, 192, 96, 32, 3, 3, 1, 1))) {  // the direct AVX-512 kernels on their own
      const ConvKernels kd{fwd_plain<conv_direct_forward>, conv2d_forward_ref, bwd_fresh_dinp<conv_direct_backward>, conv2d_backward_ref, true};
      register_conv("conv2d_direct", "x 48x32x192x96, w 32x32x3x3 pad 1", kd,
                    conv2d_geom(48, 32, 192, 96, 32, 3, 3, 1, 1), conv2d_geom(3, 32, 192, 96, 32, 3, 3, 1, 1),
                    48.0 * 192 * 96 * 32 * 32 * 9);
      const ConvKernels kd1{fwd_plain<conv_direct_forward>, conv1d_forward_ref, bwd_fresh_dinp<conv_direct_backward>, conv1d_backward_ref, true};
      register_conv("conv1d_direct", "x 8x64x1000, w 64x64x5 pad 2", kd1, conv1d_geom(8, 64, 1000, 64, 5, 1, 2, 1),
                    conv1d_geom(8, 64, 1000, 64, 5, 1, 2, 1), 8.0 * 1000 * 64 * 64 * 5);
    }
    const ConvKernels kt{conv_transpose2d_forward, conv_transpose2d_forward_ref, conv_transpose2d_backward,
                         conv_transpose2d_backward_ref};
    register_conv("conv_transpose2d", "x 48x32x96x48, w 32x32x2x2 s2", kt,
                  conv_transpose2d_geom(48, 32, 96, 48, 32, 2, 2, 2, 0),
                  conv_transpose2d_geom(3, 32, 96, 48, 32, 2, 2, 2, 0), 48.0 * 32 * 96 * 48 * 32 * 4);
    register_pool();
    const ConvKernels k1d{fwd_plain<conv1d_forward>, conv1d_forward_ref, bwd_fresh_dinp<conv1d_backward>, conv1d_backward_ref, true};
    register_conv("conv1d", "x 8x64x1000, w 64x64x5 pad 2", k1d, conv1d_geom(8, 64, 1000, 64, 5, 1, 2, 1),
                  conv1d_geom(8, 64, 1000, 64, 5, 1, 2, 1), 8.0 * 1000 * 64 * 64 * 5);
    register_gru();
    register_geodesic();
  }
} register_micro;

}  // namespace
}  // namespace choreo::bench
