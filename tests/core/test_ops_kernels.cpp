// Fast kernels (core/kernels.h) against their plain reference loops, at realistic sizes, float build.
#include <catch2/catch.hpp>
#include <cstring>
#include <limits>

#include "core/kernels.h"
#include "core/kernels_direct.h"
#include "tests/core/test_ops_util.h"

using namespace choreo;
using namespace choreo::test;
namespace k = choreo::kernels;

namespace {
constexpr double kTol = 2e-5;  // float accumulation over a few hundred terms
Generator& gen() {
  static Generator g(7);
  return g;
}
using Vec = std::vector<real>;
Vec zeros(index_t n) { return Vec(static_cast<size_t>(n), real(0)); }
// Gradient buffers start from random values: backward must ADD into them, not overwrite.
Vec prefilled(index_t n) { return randn_vec(n, gen(), 0.1f); }
}  // namespace

TEST_CASE("kernels: gemm matches the reference for every transpose and across tiles", "[kernels]") {
  const index_t M = 300, Nc = 2100, K = 37;  // more than one tile in both directions
  Vec A = randn_vec(M * K, gen()), B = randn_vec(K * Nc, gen());
  for (bool ta : {false, true})
    for (bool tb : {false, true})
      for (bool acc : {false, true}) {
        Vec c0 = prefilled(M * Nc), c1 = c0;
        k::gemm(ta, tb, M, Nc, K, A.data(), B.data(), c0.data(), acc);
        k::gemm_ref(ta, tb, M, Nc, K, A.data(), B.data(), c1.data(), acc);
        INFO("ta " << ta << " tb " << tb << " accumulate " << acc);
        CHECK(rel_err(c0, c1) < kTol);
      }
}

TEST_CASE("kernels: gemm (Eigen kernel, scratch packing buffers) equals Eigen's own product bit for bit", "[kernels]") {
  // One output tile (M <= 256, N <= 2048), so the product Eigen runs is the whole matrix: the block
  // sizes, and with them every sum, must be exactly those of Eigen's expression.
  using RowMat = Eigen::Matrix<real, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  struct Shape { index_t M, N, K; };
  for (const Shape sh : {Shape{200, 1500, 480}, Shape{64, 300, 2048}, Shape{3, 4, 5}, Shape{1, 90, 70}, Shape{90, 1, 70}}) {
    for (int t = 0; t < 4; ++t) {
      const bool ta = t & 1, tb = t & 2;
      INFO("M " << sh.M << " N " << sh.N << " K " << sh.K << " ta " << ta << " tb " << tb);
      const Vec a = randn_vec(sh.M * sh.K, gen()), b = randn_vec(sh.K * sh.N, gen()), c0 = randn_vec(sh.M * sh.N, gen());
      Vec c = c0;
      k::gemm(ta, tb, sh.M, sh.N, sh.K, a.data(), b.data(), c.data(), true);
      Eigen::Map<const RowMat> A(a.data(), ta ? sh.K : sh.M, ta ? sh.M : sh.K);
      Eigen::Map<const RowMat> B(b.data(), tb ? sh.N : sh.K, tb ? sh.K : sh.N);
      RowMat e = Eigen::Map<const RowMat>(c0.data(), sh.M, sh.N);
      if (!ta && !tb) e.noalias() += A * B;
      if (!ta && tb) e.noalias() += A * B.transpose();
      if (ta && !tb) e.noalias() += A.transpose() * B;
      if (ta && tb) e.noalias() += A.transpose() * B.transpose();
      CHECK(std::memcmp(c.data(), e.data(), sizeof(real) * c.size()) == 0);
    }
  }
}

TEST_CASE("kernels: linear and matmul forward/backward match the reference", "[kernels]") {
  const index_t M = 130, I = 70, O = 50;
  Vec x = randn_vec(M * I, gen()), w = randn_vec(O * I, gen()), b = randn_vec(O, gen()), dy = randn_vec(M * O, gen());
  Vec y0 = zeros(M * O), y1 = zeros(M * O);
  k::linear_forward(y0.data(), x.data(), w.data(), b.data(), M, I, O);
  k::linear_forward_ref(y1.data(), x.data(), w.data(), b.data(), M, I, O);
  CHECK(rel_err(y0, y1) < kTol);
  Vec dx0 = prefilled(M * I), dw0 = prefilled(O * I), db0 = prefilled(O);
  Vec dx1 = dx0, dw1 = dw0, db1 = db0;
  k::linear_backward(dx0.data(), dw0.data(), db0.data(), dy.data(), x.data(), w.data(), M, I, O);
  k::linear_backward_ref(dx1.data(), dw1.data(), db1.data(), dy.data(), x.data(), w.data(), M, I, O);
  CHECK(rel_err(dx0, dx1) < kTol);
  CHECK(rel_err(dw0, dw1) < kTol);
  CHECK(rel_err(db0, db1) < kTol);

  const index_t Bt = 3, Mm = 40, Km = 30, Nm = 50;
  Vec a = randn_vec(Bt * Mm * Km, gen()), bb = randn_vec(Bt * Km * Nm, gen()), g = randn_vec(Bt * Mm * Nm, gen());
  Vec o0 = zeros(Bt * Mm * Nm), o1 = o0;
  k::matmul_forward(o0.data(), a.data(), bb.data(), Bt, Mm, Km, Nm);
  k::matmul_forward_ref(o1.data(), a.data(), bb.data(), Bt, Mm, Km, Nm);
  CHECK(rel_err(o0, o1) < kTol);
  Vec da0 = prefilled(Bt * Mm * Km), db_0 = prefilled(Bt * Km * Nm), da1 = da0, db_1 = db_0;
  k::matmul_backward(da0.data(), db_0.data(), g.data(), a.data(), bb.data(), Bt, Mm, Km, Nm);
  k::matmul_backward_ref(da1.data(), db_1.data(), g.data(), a.data(), bb.data(), Bt, Mm, Km, Nm);
  CHECK(rel_err(da0, da1) < kTol);
  CHECK(rel_err(db_0, db_1) < kTol);
}

namespace {
using ConvFwd = void (*)(real*, const real*, const real*, const real*, const k::ConvGeom&, bool relu, real* saved);
using ConvBwd = void (*)(real*, real*, real*, const real*, const real*, const real*, const k::ConvGeom&,
                         bool overwrite_dinp, const real* saved);
using RefFwd = void (*)(real*, const real*, const real*, const real*, const k::ConvGeom&);
using RefBwd = void (*)(real*, real*, real*, const real*, const real*, const real*, const k::ConvGeom&);

// A conv kernel pair against the reference pair on random data; backward must ADD into prefilled
// gradient buffers. Then the options: the fused ReLU must equal relu(reference), overwrite_dinp
// must write dinp whatever it held (here NaN) as the reference adds into zeros, and a backward given
// what its forward saved must not need the input any more (it gets a wrong one).
void check_conv(const k::ConvGeom& g, ConvFwd fwd, RefFwd fwd_ref, ConvBwd bwd, RefBwd bwd_ref, index_t nsaved = 0) {
  const index_t nx = g.N * g.Ci * g.H * g.W, nw = g.Co * g.Ci * g.KH * g.KW, ny = g.N * g.Co * g.Ho * g.Wo;
  Vec x = randn_vec(nx, gen()), w = randn_vec(nw, gen(), 0.2f), b = randn_vec(g.Co, gen()), dy = randn_vec(ny, gen());
  Vec y0 = zeros(ny), y1 = zeros(ny);
  fwd(y0.data(), x.data(), w.data(), b.data(), g, false, nullptr);
  fwd_ref(y1.data(), x.data(), w.data(), b.data(), g);
  CHECK(rel_err(y0, y1) < kTol);
  Vec dx0 = prefilled(nx), dw0 = prefilled(nw), db0 = prefilled(g.Co), dx1 = dx0, dw1 = dw0, db1 = db0;
  bwd(dx0.data(), dw0.data(), db0.data(), dy.data(), x.data(), w.data(), g, false, nullptr);
  bwd_ref(dx1.data(), dw1.data(), db1.data(), dy.data(), x.data(), w.data(), g);
  CHECK(rel_err(dx0, dx1) < kTol);
  CHECK(rel_err(dw0, dw1) < kTol);
  CHECK(rel_err(db0, db1) < kTol);

  Vec yr = Vec(static_cast<size_t>(ny), real(-7));
  fwd(yr.data(), x.data(), w.data(), b.data(), g, true, nullptr);
  index_t negatives = 0;
  for (real& v : y1) {
    negatives += v < 0;
    v = v > 0 ? v : real(0);
  }
  REQUIRE(negatives > 0);  // the check means something
  CHECK(rel_err(yr, y1) < kTol);

  Vec dxo = Vec(static_cast<size_t>(nx), std::numeric_limits<real>::quiet_NaN()), dxz = zeros(nx);
  bwd(dxo.data(), nullptr, nullptr, dy.data(), x.data(), w.data(), g, true, nullptr);
  bwd_ref(dxz.data(), nullptr, nullptr, dy.data(), x.data(), w.data(), g);
  CHECK(rel_err(dxo, dxz) < kTol);

  if (nsaved > 0) {
    Vec saved(static_cast<size_t>(nsaved)), ys = zeros(ny), wrong_x = zeros(nx);
    fwd(ys.data(), x.data(), w.data(), b.data(), g, false, saved.data());
    CHECK(ys == y0);
    Vec dxs = dx1, dws = dw1, dbs = db1;  // the reference's results, then added to once more
    Vec dxr = dx1, dwr = dw1, dbr = db1;
    bwd(dxs.data(), dws.data(), dbs.data(), dy.data(), wrong_x.data(), w.data(), g, false, saved.data());
    bwd_ref(dxr.data(), dwr.data(), dbr.data(), dy.data(), x.data(), w.data(), g);
    CHECK(rel_err(dxs, dxr) < kTol);
    CHECK(rel_err(dws, dwr) < kTol);
    CHECK(rel_err(dbs, dbr) < kTol);
  }
}
void check_conv2d(const k::ConvGeom& g, bool one_d) {
  if (one_d)
    check_conv(g, k::conv1d_forward, k::conv1d_forward_ref, k::conv1d_backward, k::conv1d_backward_ref,
               k::conv2d_saved_size(g));
  else
    check_conv(g, k::conv2d_forward, k::conv2d_forward_ref, k::conv2d_backward, k::conv2d_backward_ref,
               k::conv2d_saved_size(g));
}
}  // namespace

TEST_CASE("kernels: conv2d 2x32x24x16 matches the reference (3x3 pad 1, stride 2, 1x1)", "[kernels]") {
  SECTION("3x3 pad 1") { check_conv2d(k::conv2d_geom(2, 32, 24, 16, 32, 3, 3, 1, 1), false); }
  SECTION("3x3 stride 2 pad 1") { check_conv2d(k::conv2d_geom(2, 32, 24, 16, 16, 3, 3, 2, 1), false); }
  SECTION("1x1") { check_conv2d(k::conv2d_geom(2, 32, 24, 16, 8, 1, 1, 1, 0), false); }
  SECTION("32x64x64 input: output positions span two im2col chunks, split mid-row") {
    check_conv2d(k::conv2d_geom(2, 32, 64, 64, 8, 3, 3, 1, 1), false);
  }
  SECTION("5x3 no pad, batch of 17 (more samples than weight-gradient groups)") {
    check_conv2d(k::conv2d_geom(17, 3, 9, 7, 4, 5, 3, 1, 0), false);
  }
}

TEST_CASE("kernels: conv1d 3x14x200 matches the reference (pad, stride, dilation)", "[kernels]") {
  SECTION("k5 pad 2") { check_conv2d(k::conv1d_geom(3, 14, 200, 16, 5, 1, 2, 1), true); }
  SECTION("k5 dilation 2 pad 4") { check_conv2d(k::conv1d_geom(3, 14, 200, 16, 5, 1, 4, 2), true); }
  SECTION("k4 stride 2 pad 1") { check_conv2d(k::conv1d_geom(3, 14, 200, 16, 4, 2, 1, 1), true); }
  SECTION("k1") { check_conv2d(k::conv1d_geom(3, 14, 200, 16, 1, 1, 0, 1), true); }
}

#if defined(__AVX512F__)
namespace {
// The direct AVX-512 kernels called on their own, at edge geometries: channel counts that leave
// remainders after every register block, rows past one band, widths with a tail vector and more
// than one register tile per row, and the generic (not unrolled) kernel-size path.
void check_direct(k::ConvGeom g) {
  g.finish();
  REQUIRE(k::conv_direct_ok(g));
  // The direct kernels' last argument is a pre-padded input, not a saved buffer: called without it.
  const ConvFwd fwd = [](real* o, const real* x, const real* w, const real* b, const k::ConvGeom& gg, bool relu, real*) {
    k::conv_direct_forward(o, x, w, b, gg, relu);
  };
  const ConvBwd bwd = [](real* dx, real* dw, real* db, const real* dy, const real* x, const real* w, const k::ConvGeom& gg,
                         bool overwrite, const real*) { k::conv_direct_backward(dx, dw, db, dy, x, w, gg, overwrite); };
  check_conv(g, fwd, k::conv2d_forward_ref, bwd, k::conv2d_backward_ref);
}
k::ConvGeom geom(index_t N, index_t Ci, index_t Co, index_t H, index_t W, index_t KH, index_t KW) {
  k::ConvGeom g;
  g.N = N, g.Ci = Ci, g.Co = Co, g.H = H, g.W = W, g.KH = KH, g.KW = KW;
  g.ph = static_cast<int>((KH - 1) / 2), g.pw = static_cast<int>((KW - 1) / 2);
  return g;
}
}  // namespace

TEST_CASE("kernels: direct convs match the reference at edge geometries", "[kernels]") {
  SECTION("3x3, Co 13, H 21, W 115 (tail vector, two tiles per row)") { check_direct(geom(3, 5, 13, 21, 115, 3, 3)); }
  SECTION("3x3, batch 20 (more samples than weight-gradient groups)") { check_direct(geom(20, 2, 3, 5, 16, 3, 3)); }
  SECTION("1x1, Co 19, W 17") { check_direct(geom(2, 7, 19, 3, 17, 1, 1)); }
  SECTION("1-d k3, Co 9, W 50") { check_direct(geom(2, 6, 9, 1, 50, 1, 3)); }
  SECTION("1-d k5, Co 6, W 33") { check_direct(geom(2, 4, 6, 1, 33, 1, 5)); }
  SECTION("5x7 (generic kernel-size path), W 20") { check_direct(geom(2, 3, 5, 9, 20, 5, 7)); }
}

TEST_CASE("kernels: strided conv1d through the polyphase split matches the reference", "[kernels]") {
  struct Case { index_t N, Ci, L, Co, K; int s, p; };
  for (const Case c : {Case{3, 14, 1000, 32, 5, 2, 2},   // the CAU encoder's first layer
                       Case{2, 64, 125, 64, 5, 2, 2},    // odd length: the last phase sample is padding
                       Case{2, 5, 200, 7, 4, 2, 1},      // even kernel: one zero tap
                       Case{2, 3, 100, 4, 3, 3, 1}}) {   // stride 3
    const k::ConvGeom g = k::conv1d_geom(c.N, c.Ci, c.L, c.Co, c.K, c.s, c.p, 1);
    INFO("Ci " << c.Ci << " L " << c.L << " K " << c.K << " stride " << c.s);
    REQUIRE(k::conv_polyphase_ok(g));
    check_conv2d(g, true);
  }
}
#endif

TEST_CASE("kernels: conv_transpose2d 2x32x12x8 and 2x4x64x64 match the reference", "[kernels]") {
  struct Case { index_t k; int s, p; };
  struct Size { index_t Ci, H, W, Co; };
  // The last size makes Co·KH·KW·H·W span two column chunks.
  for (Size z : {Size{32, 12, 8, 16}, Size{4, 64, 64, 32}})
  for (Case c : {Case{2, 2, 0}, Case{3, 2, 1}, Case{4, 2, 1}, Case{3, 1, 1}}) {
    const k::ConvGeom g = k::conv_transpose2d_geom(2, z.Ci, z.H, z.W, z.Co, c.k, c.k, c.s, c.p);
    INFO("input " << z.Ci << "x" << z.H << "x" << z.W << " kernel " << c.k << " stride " << c.s << " pad " << c.p);
    const index_t nx = g.N * g.Ci * g.H * g.W, nw = g.Ci * g.Co * g.KH * g.KW, ny = g.N * g.Co * g.Ho * g.Wo;
    Vec x = randn_vec(nx, gen()), w = randn_vec(nw, gen(), 0.2f), b = randn_vec(g.Co, gen()), dy = randn_vec(ny, gen());
    Vec y0 = zeros(ny), y1 = zeros(ny);
    k::conv_transpose2d_forward(y0.data(), x.data(), w.data(), b.data(), g);
    k::conv_transpose2d_forward_ref(y1.data(), x.data(), w.data(), b.data(), g);
    CHECK(rel_err(y0, y1) < kTol);
    Vec dx0 = prefilled(nx), dw0 = prefilled(nw), db0 = prefilled(g.Co), dx1 = dx0, dw1 = dw0, db1 = db0;
    k::conv_transpose2d_backward(dx0.data(), dw0.data(), db0.data(), dy.data(), x.data(), w.data(), g);
    k::conv_transpose2d_backward_ref(dx1.data(), dw1.data(), db1.data(), dy.data(), x.data(), w.data(), g);
    CHECK(rel_err(dx0, dx1) < kTol);
    CHECK(rel_err(dw0, dw1) < kTol);
    CHECK(rel_err(db0, db1) < kTol);
  }
}

TEST_CASE("kernels: max_pool2d matches the reference, including ties", "[kernels]") {
  const index_t N = 2, C = 8, H = 24, W = 17;
  Vec x = randn_vec(N * C * H * W, gen());
  for (size_t i = 0; i < x.size(); i += 7) x[i] = 1.5f;  // plant ties: the first maximum must win
  for (int kk : {2, 3})
    for (int s : {kk, 2}) {
      INFO("kernel " << kk << " stride " << s);
      const index_t Ho = (H - kk) / s + 1, Wo = (W - kk) / s + 1;
      Vec y0 = zeros(N * C * Ho * Wo), y1 = y0, dy = randn_vec(N * C * Ho * Wo, gen());
      k::max_pool2d_forward(y0.data(), x.data(), N, C, H, W, kk, s);
      k::max_pool2d_forward_ref(y1.data(), x.data(), N, C, H, W, kk, s);
      CHECK(y0 == y1);
      Vec dx0 = prefilled(N * C * H * W), dx1 = dx0;
      k::max_pool2d_backward(dx0.data(), dy.data(), x.data(), N, C, H, W, kk, s);
      k::max_pool2d_backward_ref(dx1.data(), dy.data(), x.data(), N, C, H, W, kk, s);
      CHECK(rel_err(dx0, dx1) < kTol);
    }
}

TEST_CASE("kernels: max_pool2d 2x2 picks the first maximum and the first NaN of each window, like the reference", "[kernels]") {
  // The k = s = 2 fast path compares with selects; every window here holds a tie or NaN pattern.
  const index_t N = 1, C = 3, H = 8, W = 2 * 70 + 1;  // more than one 64-output chunk, odd width
  const real nan = std::numeric_limits<real>::quiet_NaN();
  Vec x = randn_vec(N * C * H * W, gen());
  const index_t Ho = H / 2, Wo = W / 2;
  for (index_t pl = 0; pl < N * C; ++pl)
    for (index_t oh = 0; oh < Ho; ++oh)
      for (index_t ow = 0; ow < Wo; ++ow) {
        real* w0 = x.data() + (pl * H + 2 * oh) * W + 2 * ow;
        real* w1 = w0 + W;
        switch ((ow + oh + pl) % 6) {
          case 0: w0[0] = w0[1] = w1[0] = w1[1] = 2.0f; break;  // all equal: position 0
          case 1: w0[1] = w1[1] = 3.0f; w0[0] = w1[0] = -1.0f; break;  // tie at 1 and 3: position 1
          case 2: w1[0] = nan; break;                            // a NaN wins
          case 3: w1[0] = nan; w1[1] = nan; break;               // the first NaN wins
          case 4: w0[0] = 5.0f; w1[1] = 5.0f; break;             // tie at 0 and 3: position 0
          default: break;                                        // random values
        }
      }
  Vec y0 = zeros(N * C * Ho * Wo), y1 = y0, dy = randn_vec(N * C * Ho * Wo, gen());
  k::max_pool2d_forward(y0.data(), x.data(), N, C, H, W, 2, 2);
  k::max_pool2d_forward_ref(y1.data(), x.data(), N, C, H, W, 2, 2);
  CHECK(std::memcmp(y0.data(), y1.data(), y0.size() * sizeof(real)) == 0);  // NaNs compared as bits
  Vec dx0 = prefilled(N * C * H * W), dx1 = dx0;
  k::max_pool2d_backward(dx0.data(), dy.data(), x.data(), N, C, H, W, 2, 2);
  k::max_pool2d_backward_ref(dx1.data(), dy.data(), x.data(), N, C, H, W, 2, 2);
  CHECK(dx0 == dx1);  // each element gets at most one window's gradient: exact
}

TEST_CASE("kernels: GRU forward and backward through time match the reference", "[kernels]") {
  const index_t N = 4, T = 25, I = 30, Hd = 16, G = 3 * Hd;
  Vec x = randn_vec(N * T * I, gen()), h0 = randn_vec(N * Hd, gen(), 0.5f);
  Vec wih = randn_vec(G * I, gen(), 0.25f), whh = randn_vec(G * Hd, gen(), 0.25f);
  Vec bih = randn_vec(G, gen(), 0.1f), bhh = randn_vec(G, gen(), 0.1f), dy = randn_vec(N * T * Hd, gen());
  Vec y0 = zeros(N * T * Hd), y1 = y0, c0 = zeros(N * T * 4 * Hd), c1 = c0;
  k::gru_forward(y0.data(), c0.data(), x.data(), h0.data(), wih.data(), whh.data(), bih.data(), bhh.data(), N, T, I, Hd);
  k::gru_forward_ref(y1.data(), c1.data(), x.data(), h0.data(), wih.data(), whh.data(), bih.data(), bhh.data(), N, T, I,
                     Hd);
  CHECK(rel_err(y0, y1) < kTol);
  CHECK(rel_err(c0, c1) < kTol);
  Vec dx0 = prefilled(N * T * I), dh00 = prefilled(N * Hd), dwih0 = prefilled(G * I), dwhh0 = prefilled(G * Hd),
      dbih0 = prefilled(G), dbhh0 = prefilled(G);
  Vec dx1 = dx0, dh01 = dh00, dwih1 = dwih0, dwhh1 = dwhh0, dbih1 = dbih0, dbhh1 = dbhh0;
  k::gru_backward(dx0.data(), dh00.data(), dwih0.data(), dwhh0.data(), dbih0.data(), dbhh0.data(), dy.data(), y0.data(),
                  c0.data(), x.data(), h0.data(), wih.data(), whh.data(), N, T, I, Hd);
  k::gru_backward_ref(dx1.data(), dh01.data(), dwih1.data(), dwhh1.data(), dbih1.data(), dbhh1.data(), dy.data(),
                      y1.data(), c1.data(), x.data(), h0.data(), wih.data(), whh.data(), N, T, I, Hd);
  CHECK(rel_err(dx0, dx1) < 1e-4);
  CHECK(rel_err(dh00, dh01) < 1e-4);
  CHECK(rel_err(dwih0, dwih1) < 1e-4);
  CHECK(rel_err(dwhh0, dwhh1) < 1e-4);
  CHECK(rel_err(dbih0, dbih1) < 1e-4);
  CHECK(rel_err(dbhh0, dbhh1) < 1e-4);
}

TEST_CASE("kernels: geodesic angle is accurate to float rounding over the whole range [0, pi]", "[kernels]") {
  // pred = a scaled identity, target = a rotation by a known angle about a varying axis. The fast
  // kernel's own atan2 (range reduction at tan(pi/8) and at s = c) must hold every angle to a few
  // float ulps, on both sides of each reduction and at the ends.
  const index_t Q = 20001;
  Vec p(static_cast<size_t>(4 * Q)), t(static_cast<size_t>(4 * Q)), a = zeros(Q);
  std::vector<double> want(static_cast<size_t>(Q));
  const double pi = 3.14159265358979323846;
  for (index_t q = 0; q < Q; ++q) {
    const double th = pi * double(q) / double(Q - 1);
    const double ax[3] = {std::cos(0.7 * q), std::sin(0.7 * q) * std::cos(1.3 * q), std::sin(0.7 * q) * std::sin(1.3 * q)};
    p[4 * q] = real(1.7);
    p[4 * q + 1] = p[4 * q + 2] = p[4 * q + 3] = 0;
    t[4 * q] = static_cast<real>(std::cos(th / 2));
    for (int j = 0; j < 3; ++j) t[4 * q + 1 + j] = static_cast<real>(std::sin(th / 2) * ax[j]);
    want[static_cast<size_t>(q)] = th;
  }
  k::geodesic_forward(a.data(), p.data(), t.data(), Q);
  double worst = 0;
  for (index_t q = 0; q < Q; ++q) worst = std::max(worst, std::abs(double(a[q]) - want[static_cast<size_t>(q)]));
  CHECK(worst < 1e-6);  // the float target itself is only good to ~2e-7 rad
}

TEST_CASE("kernels: geodesic forward and backward match the reference", "[kernels]") {
  const index_t Q = 5000;
  Vec p = randn_vec(4 * Q, gen()), t = randn_vec(4 * Q, gen());
  for (index_t q = 0; q < Q; ++q) {  // unit targets; a few predictions equal to their target (angle 0)
    real n = 0;
    for (int j = 0; j < 4; ++j) n += t[4 * q + j] * t[4 * q + j];
    for (int j = 0; j < 4; ++j) t[4 * q + j] /= std::sqrt(n);
    if (q % 97 == 0)
      for (int j = 0; j < 4; ++j) p[4 * q + j] = -2 * t[4 * q + j];
  }
  Vec a0 = zeros(Q), a1 = zeros(Q);
  const double s0 = k::geodesic_forward(a0.data(), p.data(), t.data(), Q);
  const double s1 = k::geodesic_forward_ref(a1.data(), p.data(), t.data(), Q);
  CHECK(rel_err(a0, a1) < 1e-5);
  CHECK(s0 == Approx(s1).epsilon(1e-6));
  Vec dp0 = prefilled(4 * Q), dt0 = prefilled(4 * Q), dp1 = dp0, dt1 = dt0;
  k::geodesic_backward(dp0.data(), dt0.data(), 0.5f, p.data(), t.data(), Q);
  k::geodesic_backward_ref(dp1.data(), dt1.data(), 0.5f, p.data(), t.data(), Q);
  CHECK(rel_err(dp0, dp1) < 1e-5);
  CHECK(rel_err(dt0, dt1) < 1e-5);
}
