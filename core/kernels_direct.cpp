// Direct AVX-512 convolution for stride-1 "same" convs (see kernels_direct.h; strategy in
// docs/performance.md). NCHW throughout; vectors run along W (16 floats), so the register tile is
// COB output channels × NV vectors of one output row, fed by broadcast weights and unaligned loads
// from a zero-padded copy of the input rows (no masks in the hot loop, no im2col buffer).
//
// Dims: N batch, Ci/Co channels, H×W image (Ho = H, Wo = W), KH×KW kernel, ph/pw padding,
// Wp padded row pitch, NV vectors per register tile, COB output channels per register tile.
#include "core/kernels_direct.h"

#include <algorithm>
#include <cstring>
#include <type_traits>

#include "core/ops_util.h"

#define CHOREO_DIRECT_IS_float 1
#define CHOREO_DIRECT_IS_double 0
#define CHOREO_DIRECT_CAT2(a, b) a##b
#define CHOREO_DIRECT_CAT(a, b) CHOREO_DIRECT_CAT2(a, b)
#if defined(__AVX512F__) && CHOREO_DIRECT_CAT(CHOREO_DIRECT_IS_, CHOREO_REAL)
#define CHOREO_HAVE_DIRECT 1
#include <immintrin.h>
#else
#define CHOREO_HAVE_DIRECT 0
#endif

namespace choreo::kernels {

#if CHOREO_HAVE_DIRECT
namespace {

constexpr index_t kRowBand = 16;  // forward: output rows per work item
constexpr index_t kDwBand = 8;    // weight gradient: output rows per pass (their packed dout stays in L1)
constexpr index_t kDwSamples = 16;  // 1-d weight gradient: samples per pass (one row each)
constexpr int kMaxNV = 6;         // vectors per register tile (6 × 16 = 96 columns)
constexpr index_t kMinItems = 8;  // forward: fewer (sample, band) items than this are split by channel blocks

// Per-thread scratch (detail::grow_scratch): padded input rows, packed weights, the weight
// gradient's group partials, packed dout.
thread_local Buffer tl_pad, tl_wpack, tl_partial, tl_dpack;

// Loads a vector once into a register: without this, GCC folds the load into every FMA that uses
// it (one memory operand per FMA), which makes the tile load-bound instead of FMA-bound.
inline void keep_in_register(__m512& v) { asm volatile("" : "+v"(v)); }

inline index_t padded_pitch(index_t W) { return (W + 15) / 16 * 16 + 16; }
inline __mmask16 tail_mask(index_t W) {
  const int r = static_cast<int>(W % 16);
  return r == 0 ? __mmask16(0xFFFF) : __mmask16((1u << r) - 1);
}

// xp [C, rows, Wp]: padded row r holds input row r0 + r (zeros outside [0, H)), padded column c holds
// input column c − pw (zeros outside [0, W)).
void pad_band(const float* x, index_t C, index_t H, index_t W, index_t r0, index_t rows, int pw, index_t Wp,
              float* xp) {
  for (index_t c = 0; c < C; ++c)
    for (index_t r = 0; r < rows; ++r) {
      float* d = xp + (c * rows + r) * Wp;
      const index_t ih = r0 + r;
      if (ih < 0 || ih >= H) {
        std::memset(d, 0, sizeof(float) * static_cast<size_t>(Wp));
        continue;
      }
      std::memset(d, 0, sizeof(float) * static_cast<size_t>(pw));
      std::memcpy(d + pw, x + (c * H + ih) * W, sizeof(float) * static_cast<size_t>(W));
      std::memset(d + pw + W, 0, sizeof(float) * static_cast<size_t>(Wp - pw - W));
    }
}

// 1-d (H = 1): xp [C, rows, Wp] with padded row r = sample r of x [rows, C, W].
void pad_samples(const float* x, index_t C, index_t W, index_t rows, int pw, index_t Wp, float* xp) {
  for (index_t c = 0; c < C; ++c)
    for (index_t r = 0; r < rows; ++r) {
      float* d = xp + (c * rows + r) * Wp;
      std::memset(d, 0, sizeof(float) * static_cast<size_t>(pw));
      std::memcpy(d + pw, x + (r * C + c) * W, sizeof(float) * static_cast<size_t>(W));
      std::memset(d + pw + W, 0, sizeof(float) * static_cast<size_t>(Wp - pw - W));
    }
}

// ---- forward tile: out[co0 .. co0+COB)[row][w0 .. w0+16·NV) -----------------------------------------
// xr0: padded band at column w0, local row `lo` of the output band; wb: this block's weights, packed
// [Ci, KH, KW, COB] (see pack_blocked). Taps are summed in (ci, kh, kw) order onto the bias (or onto
// out when accumulating); relu applies max(·, 0) as the tile is stored (a fused ReLU costs no pass
// over memory of its own).
// KHC/KWC: the kernel size when known at compile time (0: use KH/KW) — a fixed size lets GCC unroll
// the taps and keep all COB·NV accumulators in registers across them (with runtime loops it spilled
// part of the tile at every kernel row).
template <int COB, int NV, int KHC, int KWC>
inline void fwd_tile(const float* xr0, index_t rows, index_t Wp, index_t Ci, int KH_, int KW_, const float* wb,
                     float* out, index_t oplane, __mmask16 tail, const float* bias, bool accumulate, bool relu) {
  __m512 acc[COB][NV];
  for (int c = 0; c < COB; ++c)
    for (int j = 0; j < NV; ++j) {
      if (accumulate) {
        const float* o = out + c * oplane + 16 * j;
        acc[c][j] = j == NV - 1 ? _mm512_maskz_loadu_ps(tail, o) : _mm512_loadu_ps(o);
      } else {
        acc[c][j] = _mm512_set1_ps(bias ? bias[c] : 0.0f);
      }
    }
  const int KH = KHC ? KHC : KH_, KW = KWC ? KWC : KW_;
  for (index_t ci = 0; ci < Ci; ++ci)
    for (int kh = 0; kh < KH; ++kh) {
      const float* xr = xr0 + (ci * rows + kh) * Wp;
      const float* wk = wb + (ci * KH + kh) * KW * COB;
      for (int kw = 0; kw < KW; ++kw) {
        __m512 xv[NV];
        for (int j = 0; j < NV; ++j) {
          xv[j] = _mm512_loadu_ps(xr + 16 * j + kw);
          keep_in_register(xv[j]);
        }
        for (int c = 0; c < COB; ++c) {
          const __m512 b = _mm512_set1_ps(wk[kw * COB + c]);
          for (int j = 0; j < NV; ++j) acc[c][j] = _mm512_fmadd_ps(xv[j], b, acc[c][j]);
        }
      }
    }
  if (relu)  // max(NaN, 0) gives 0 here (the second operand), as relu()'s x > 0 ? x : 0 does
    for (int c = 0; c < COB; ++c)
      for (int j = 0; j < NV; ++j) acc[c][j] = _mm512_max_ps(acc[c][j], _mm512_setzero_ps());
  for (int c = 0; c < COB; ++c)
    for (int j = 0; j < NV; ++j) {
      float* o = out + c * oplane + 16 * j;
      if (j == NV - 1) _mm512_mask_storeu_ps(o, tail, acc[c][j]);
      else _mm512_storeu_ps(o, acc[c][j]);
    }
}

// Not inlined: inside the sweep loops of direct_conv_k GCC spilled an accumulator to the stack
// (a load and store on every tap, −25 %); as a function of its own the tile gets all 32 registers.
template <int COB, int KHC, int KWC>
__attribute__((noinline)) void fwd_tile_nv(int nv, const float* xr0, index_t rows, index_t Wp, index_t Ci, int KH,
                                           int KW, const float* wb, float* out, index_t oplane, __mmask16 tail,
                                           const float* bias, bool acc, bool relu) {
#define CHOREO_FWD_TILE(NVv) \
  fwd_tile<COB, NVv, KHC, KWC>(xr0, rows, Wp, Ci, KH, KW, wb, out, oplane, tail, bias, acc, relu)
  switch (nv) {
    case 1: return CHOREO_FWD_TILE(1);
    case 2: return CHOREO_FWD_TILE(2);
    case 3: return CHOREO_FWD_TILE(3);
    case 4: return CHOREO_FWD_TILE(4);
    case 5: return CHOREO_FWD_TILE(5);
    default: return CHOREO_FWD_TILE(6);
  }
#undef CHOREO_FWD_TILE
}

// How a row of nvt column vectors is cut into register tiles, and how many output channels a tile
// holds: blocks of nearly equal width (at most kMaxNV vectors; 63 = 8·6 + 3·5, not 10·6 + 3), and
// COB = 4 channels for wide tiles, 8 for narrow ones, so a tile keeps about 24 accumulators.
struct TilePlan {
  index_t nblocks, nvt;
  int cob;
  index_t begin(index_t b) const { return b * nvt / nblocks; }
};
TilePlan tile_plan(index_t W) {
  const index_t nvt = (W + 15) / 16, nblocks = (nvt + kMaxNV - 1) / kMaxNV;
  const index_t widest = (nvt + nblocks - 1) / nblocks;
  return {nblocks, nvt, widest >= 4 ? 4 : 8};
}

// wp = the weights of a conv with Cout outputs, Cin inputs and KK taps, in the forward tiles'
// layout: output channels in blocks of cob (the last Cout % cob one at a time), block co0 of B
// channels at wp + co0·Cin·KK as [Cin, KK, B]. So a tile's weights are one contiguous run, L1-resident
// across the rows it sweeps, and its COB broadcasts per tap come from one cache line. w(co, ci, k)
// gives the logical weight.
template <class Get>
void pack_blocked(float* wp, index_t Cout, index_t Cin, index_t KK, int cob, Get w) {
  const index_t CK = Cin * KK;
  index_t co0 = 0;
  const auto block = [&](index_t B) {
    float* d = wp + co0 * CK;
    for (index_t ci = 0; ci < Cin; ++ci)
      for (index_t k = 0; k < KK; ++k)
        for (index_t c = 0; c < B; ++c) d[(ci * KK + k) * B + c] = w(co0 + c, ci, k);
    co0 += B;
  };
  while (co0 + cob <= Cout) block(cob);
  while (co0 < Cout) block(1);
}

// out [N, Co, H, W] (=|+=) conv(in [N, Ci, H, W], weights wp packed by pack_blocked with
// tile_plan(W).cob) + bias, then max(·, 0) when relu. in_padded (1-d only, else nullptr): the input
// already padded by the caller, [N, Ci, Wp] as pad_band lays out one sample — then no copy is made.
// One work item per (sample, band of kRowBand output rows); each owns its block of out. Within a
// band, a channel block sweeps all the band's rows before the next block starts: its weights stay in
// L1, and consecutive rows share KH − 1 of their input rows. (Rows outer and blocks inner, the input
// rows of one output row and every block's weights — 43 + 37 KB for the U-Net's 32 → 32 3×3 —
// overflowed the 48 KB L1 at every tile.)
template <int KHC, int KWC>
void direct_conv_k(float* out, const float* in, const float* wp, const float* bias, index_t N, index_t Ci, index_t Co,
                 index_t H, index_t W, int KH, int KW, int ph, int pw, bool accumulate, bool relu,
                 const float* in_padded) {
  const index_t Wp = padded_pitch(W), nbands = (H + kRowBand - 1) / kRowBand;
  const index_t plane = H * W, CK = Ci * KH * KW;
  const TilePlan tp = tile_plan(W);
  const __mmask16 tail = tail_mask(W);
  // Few (sample, band) items — batch-1 inference, a 1-d conv at batch 1 has one — are also split by
  // blocks of output channels, so both cores get work. Each part pads its own copy of the band (a
  // small cost next to its share of the taps); every output is still computed by one item, in the
  // same order, so the split changes no result.
  const index_t nfull = Co / tp.cob, sb = N * nbands;
  const index_t nsplit = sb >= kMinItems ? 1 : std::max<index_t>(1, std::min(nfull, (kMinItems + sb - 1) / sb));
  detail::parallel_for(sb * nsplit > 1, sb * nsplit, [&](index_t item) {
    const index_t part = item % nsplit, nb = item / nsplit;
    const index_t n = nb / nbands, oh0 = (nb % nbands) * kRowBand, oh1 = std::min(H, oh0 + kRowBand);
    const index_t rows = oh1 - oh0 + KH - 1;
    const float* xp = in_padded ? in_padded + n * Ci * Wp : nullptr;  // rows = 1 then
    if (!xp) {
      float* pad = detail::grow_scratch(tl_pad, Ci * rows * Wp);
      pad_band(in + n * Ci * plane, Ci, H, W, oh0 - ph, rows, pw, Wp, pad);
      xp = pad;
    }
    const index_t blk0 = part * nfull / nsplit, blk1 = (part + 1) * nfull / nsplit;
    for (index_t vb = 0; vb < tp.nblocks; ++vb) {
      const index_t v0 = tp.begin(vb);
      const int nv = static_cast<int>(tp.begin(vb + 1) - v0);
      const __mmask16 tm = vb == tp.nblocks - 1 ? tail : __mmask16(0xFFFF);
      const auto sweep = [&](auto cob, index_t co0) {  // block co0 of cob channels over the band's rows
        constexpr int B = decltype(cob)::value;
        const float* wb = wp + co0 * CK;
        const float* bb = bias ? bias + co0 : nullptr;
        for (index_t oh = oh0; oh < oh1; ++oh)
          fwd_tile_nv<B, KHC, KWC>(nv, xp + (oh - oh0) * Wp + 16 * v0, rows, Wp, Ci, KH, KW, wb,
                                   out + (n * Co + co0) * plane + oh * W + 16 * v0, plane, tm, bb, accumulate, relu);
      };
      for (index_t blk = blk0; blk < blk1; ++blk) {
        if (tp.cob == 4) sweep(std::integral_constant<int, 4>{}, blk * 4);
        else sweep(std::integral_constant<int, 8>{}, blk * 8);
      }
      if (part == nsplit - 1)  // the leftover channels, one at a time
        for (index_t co0 = nfull * tp.cob; co0 < Co; ++co0) sweep(std::integral_constant<int, 1>{}, co0);
    }
  });
}

// The kernel sizes the models use get their own unrolled instance; others run the generic loops.
void direct_conv(float* out, const float* in, const float* wp, const float* bias, index_t N, index_t Ci, index_t Co,
                 index_t H, index_t W, int KH, int KW, int ph, int pw, bool accumulate, bool relu,
                 const float* in_padded = nullptr) {
  const auto run = [&](auto kh, auto kw) {
    direct_conv_k<decltype(kh)::value, decltype(kw)::value>(out, in, wp, bias, N, Ci, Co, H, W, KH, KW, ph, pw,
                                                            accumulate, relu, in_padded);
  };
  using I0 = std::integral_constant<int, 0>;
  using I1 = std::integral_constant<int, 1>;
  using I3 = std::integral_constant<int, 3>;
  using I5 = std::integral_constant<int, 5>;
  if (KH == 3 && KW == 3) run(I3{}, I3{});
  else if (KH == 1 && KW == 1) run(I1{}, I1{});
  else if (KH == 1 && KW == 3) run(I1{}, I3{});
  else if (KH == 1 && KW == 5) run(I1{}, I5{});
  else run(I0{}, I0{});
}

// ---- weight gradient ------------------------------------------------------------------------------
// The band's dout rows are first packed per block of COB output channels as [r][j][c][16] (the tail
// vector of a row zero-filled), so a register tile reads its COB dout vectors from one contiguous,
// L1-resident run. Read in place they are H·W floats apart — a multiple of 4 KiB at the U-Net's
// sizes — and the 8 streams fought over the same L1 sets: the kernel ran at half the speed.
// (Channel c, row r of the band starts at d0 + c·cstride + r·rstride.) The same read also sums the
// bias gradient: bacc[c] += the band's sum for channel c (16 lane sums, then reduced).
template <int COB>
void dw_pack(float* dpk, const float* d0, index_t cstride, index_t rstride, index_t nrows, index_t nvt,
             __mmask16 tail, float* bacc) {
  __m512 bsum[COB];
  for (int c = 0; c < COB; ++c) bsum[c] = _mm512_setzero_ps();
  for (index_t r = 0; r < nrows; ++r)
    for (index_t j = 0; j < nvt; ++j)
      for (int c = 0; c < COB; ++c) {
        const float* src = d0 + c * cstride + r * rstride + 16 * j;
        const __m512 v = j == nvt - 1 ? _mm512_maskz_loadu_ps(tail, src) : _mm512_loadu_ps(src);
        _mm512_store_ps(dpk + ((r * nvt + j) * COB + c) * 16, v);
        bsum[c] = _mm512_add_ps(bsum[c], v);
      }
  for (int c = 0; c < COB; ++c) bacc[c] += _mm512_reduce_add_ps(bsum[c]);
}

// acc (layout [Co, Ci, KH, KW]) for COB channels, one (ci, kh) input row: += Σ over the band's rows
// and column vectors of dout[co] · x shifted by kw, summed per lane in registers and reduced once at
// the end. (Per-lane sums kept in memory instead, [Co·Ci·KH·KW, 16], are 16× larger — 1.3 MB for
// 64→64 k5, more than this CPU's L2 — and the read-modify-write of them bounded the kernel.) Both
// operands are loaded into registers once (keep_in_register): folded into the FMAs, each dout vector
// would be loaded KW times and the tile would be load-bound.
template <int COB, int KW>
inline void dw_pass(float* accp, index_t cstride, const float* xr0, index_t xrs, const float* dpk, index_t nrows,
                    index_t nvt) {
  __m512 a[COB][KW];
  for (int c = 0; c < COB; ++c)
    for (int k = 0; k < KW; ++k) a[c][k] = _mm512_setzero_ps();
  for (index_t r = 0; r < nrows; ++r) {
    const float* xr = xr0 + r * xrs;
    for (index_t j = 0; j < nvt; ++j) {
      __m512 xv[KW];
      for (int k = 0; k < KW; ++k) {
        xv[k] = _mm512_loadu_ps(xr + 16 * j + k);
        keep_in_register(xv[k]);
      }
      const float* dp = dpk + (r * nvt + j) * COB * 16;
      for (int c = 0; c < COB; ++c) {
        __m512 d = _mm512_load_ps(dp + 16 * c);
        keep_in_register(d);
        for (int k = 0; k < KW; ++k) a[c][k] = _mm512_fmadd_ps(d, xv[k], a[c][k]);
      }
    }
  }
  for (int c = 0; c < COB; ++c)
    for (int k = 0; k < KW; ++k) accp[c * cstride + k] += _mm512_reduce_add_ps(a[c][k]);
}

// One band of nrows output rows: for each block of COB output channels (its packed dout stays in L1),
// every (ci, kh) row of the padded input band streams past the same register tile.
// Padded input channel ci, row r: xp + ci·xcs + r·xrs; dout channel co, band row r: d0 + co·dc + r·dr.
// acc [Co·Ci·KH·KW + Co]: the weight taps' sums, then the bias's.
template <int KW>
void dw_band(float* acc, index_t Ci, index_t KH, index_t Co, const float* xp, index_t xcs, index_t xrs,
             const float* d0, index_t dc, index_t dr, index_t W, index_t nrows, __mmask16 tail, float* dpk) {
  constexpr int COB = KW == 1 ? 16 : KW == 3 ? 8 : KW == 5 ? 4 : 3;
  const index_t cstride = Ci * KH * KW, nvt = (W + 15) / 16;
  auto channels = [&](auto cob, index_t co0) {
    constexpr int B = decltype(cob)::value;
    dw_pack<B>(dpk, d0 + co0 * dc, dc, dr, nrows, nvt, tail, acc + Co * cstride + co0);
    for (index_t ci = 0; ci < Ci; ++ci)
      for (index_t kh = 0; kh < KH; ++kh)
        dw_pass<B, KW>(acc + co0 * cstride + (ci * KH + kh) * KW, cstride, xp + ci * xcs + kh * xrs, xrs, dpk,
                       nrows, nvt);
  };
  index_t co0 = 0;
  for (; co0 + COB <= Co; co0 += COB) channels(std::integral_constant<int, COB>{}, co0);
  // The rest in blocks of 8, 4, 2, 1 (each smaller than COB), not one channel at a time.
  if constexpr (COB > 8) for (; co0 + 8 <= Co; co0 += 8) channels(std::integral_constant<int, 8>{}, co0);
  if constexpr (COB > 4) for (; co0 + 4 <= Co; co0 += 4) channels(std::integral_constant<int, 4>{}, co0);
  if constexpr (COB > 2) for (; co0 + 2 <= Co; co0 += 2) channels(std::integral_constant<int, 2>{}, co0);
  for (; co0 < Co; ++co0) channels(std::integral_constant<int, 1>{}, co0);
}

// dweight [Co, Ci, KH, KW] += Σ_n dout[n] ⋆ x[n], and dbias [Co] (may be nullptr) += Σ_n Σ_p dout[n]
// (summed as dout is packed): per batch group one partial, [Co·Ci·KH·KW + Co]; partials added in
// group order. x_padded (1-d only, else nullptr): x already padded as [N, Ci, Wp]
// (see direct_conv_k), read in place.
void direct_dweight(float* dweight, float* dbias, const float* dout, const float* x, index_t N, index_t Ci, index_t Co,
                    index_t H, index_t W, int KH, int KW, int ph, int pw, const float* x_padded = nullptr) {
  const index_t WK = Co * Ci * KH * KW, WL = WK + Co;  // weight taps, then the bias
  const index_t G = std::min(N, kBatchGroups), Wp = padded_pitch(W), nvt = (W + 15) / 16;
  constexpr index_t kMaxCOB = 16;
  const index_t plane = H * W;
  const __mmask16 tail = tail_mask(W);
  float* partial = detail::grow_scratch(tl_partial, G * WL);
  detail::parallel_for(G > 1, G, [&](index_t gi) {
    float* acc = partial + gi * WL;
    std::memset(acc, 0, sizeof(float) * static_cast<size_t>(WL));
    const index_t n0 = gi * N / G, n1 = (gi + 1) * N / G;
    // xcs, xrs: channel and row strides of the padded input xp.
    const auto band = [&](const float* xp, index_t xcs, index_t xrs, const float* d0, index_t dc, index_t dr,
                          index_t nrows) {
      float* dpk = detail::grow_scratch(tl_dpack, kMaxCOB * nrows * nvt * 16);
      switch (KW) {
        case 1: dw_band<1>(acc, Ci, KH, Co, xp, xcs, xrs, d0, dc, dr, W, nrows, tail, dpk); break;
        case 3: dw_band<3>(acc, Ci, KH, Co, xp, xcs, xrs, d0, dc, dr, W, nrows, tail, dpk); break;
        case 5: dw_band<5>(acc, Ci, KH, Co, xp, xcs, xrs, d0, dc, dr, W, nrows, tail, dpk); break;
        default: dw_band<7>(acc, Ci, KH, Co, xp, xcs, xrs, d0, dc, dr, W, nrows, tail, dpk); break;
      }
    };
    if (H == 1) {
      // 1-d: a row holds one sample, so the band's rows are kDwSamples consecutive samples — the
      // register tile then sums over all of them before touching the accumulators in memory.
      // As many samples as keep a channel block's packed dout (rows · vectors · COB) near 48 vectors
      // per channel — L1-sized, like the 2-d band of 8 rows × 6 vectors.
      const index_t per = std::max<index_t>(1, std::min<index_t>(kDwSamples, 48 / nvt));
      for (index_t s0 = n0; s0 < n1; s0 += per) {
        const index_t nrows = std::min(per, n1 - s0);
        if (x_padded) {  // sample r, channel ci at x_padded + ((s0 + r)·Ci + ci)·Wp
          band(x_padded + s0 * Ci * Wp, Wp, Ci * Wp, dout + s0 * Co * W, W, Co * W, nrows);
          continue;
        }
        float* xp = detail::grow_scratch(tl_pad, Ci * nrows * Wp);
        pad_samples(x + s0 * Ci * W, Ci, W, nrows, pw, Wp, xp);
        band(xp, nrows * Wp, Wp, dout + s0 * Co * W, W, Co * W, nrows);
      }
    } else {
      for (index_t n = n0; n < n1; ++n)
        for (index_t oh0 = 0; oh0 < H; oh0 += kDwBand) {
          const index_t nrows = std::min(kDwBand, H - oh0), rows = nrows + KH - 1;
          float* xp = detail::grow_scratch(tl_pad, Ci * rows * Wp);
          pad_band(x + n * Ci * plane, Ci, H, W, oh0 - ph, rows, pw, Wp, xp);
          band(xp, rows * Wp, Wp, dout + n * Co * plane + oh0 * W, plane, W, nrows);
        }
    }
  });
  detail::parallel_for(G * WL > detail::kParallelMin, WL, [&](index_t i) {
    float* d = i < WK ? dweight + i : dbias ? dbias + (i - WK) : nullptr;
    if (!d) return;
    float s = *d;
    for (index_t gi = 0; gi < G; ++gi) s += partial[gi * WL + i];
    *d = s;
  });
}

// dbias[co] += Σ_n Σ_p dout[n, co, p]: one channel per iteration, samples in order, 16 lanes per sum.
void direct_dbias(float* dbias, const float* dout, index_t N, index_t Co, index_t P) {
  const __mmask16 tail = tail_mask(P);
  const index_t nv = (P + 15) / 16;
  detail::parallel_for(Co > 1 && N * Co * P > detail::kParallelMin, Co, [&](index_t co) {
    __m512 s = _mm512_setzero_ps();
    for (index_t n = 0; n < N; ++n) {
      const float* d = dout + (n * Co + co) * P;
      for (index_t j = 0; j < nv; ++j)
        s = _mm512_add_ps(s, _mm512_maskz_loadu_ps(j == nv - 1 ? tail : __mmask16(0xFFFF), d + 16 * j));
    }
    dbias[co] += _mm512_reduce_add_ps(s);
  });
}

}  // namespace
#endif  // CHOREO_HAVE_DIRECT

bool conv_direct_ok(const ConvGeom& g) {
#if CHOREO_HAVE_DIRECT
  return g.N >= 1 && g.Ci >= 1 && g.Co >= 1 && g.sh == 1 && g.sw == 1 && g.dh == 1 && g.dw == 1 && g.KH % 2 == 1 &&
         g.KW % 2 == 1 && g.KH <= 7 && g.KW <= 7 && g.ph == (g.KH - 1) / 2 && g.pw == (g.KW - 1) / 2 && g.W >= 16 &&
         g.Ho == g.H && g.Wo == g.W;
#else
  (void)g;
  return false;
#endif
}

index_t conv_direct_pitch(index_t W) {
#if CHOREO_HAVE_DIRECT
  return padded_pitch(W);
#else
  return W;
#endif
}

void conv_direct_forward(real* out, const real* inp, const real* weight, const real* bias, const ConvGeom& g,
                         bool relu, const real* inp_padded) {
#if CHOREO_HAVE_DIRECT
  if (inp_padded && g.H != 1) throw std::logic_error("conv_direct_forward: a padded input is 1-d only");
  const index_t KK = g.KH * g.KW;
  float* wp = detail::grow_scratch(tl_wpack, g.Co * g.Ci * KK);  // blocks of [Ci, KH, KW, cob]
  pack_blocked(wp, g.Co, g.Ci, KK, tile_plan(g.W).cob,
               [&](index_t co, index_t ci, index_t k) { return weight[(co * g.Ci + ci) * KK + k]; });
  direct_conv(out, inp, wp, bias, g.N, g.Ci, g.Co, g.H, g.W, static_cast<int>(g.KH), static_cast<int>(g.KW), g.ph,
              g.pw, false, relu, inp_padded);
#else
  (void)out, (void)inp, (void)weight, (void)bias, (void)g, (void)relu, (void)inp_padded;
  throw std::logic_error("conv_direct_forward: not built (needs float and AVX-512)");
#endif
}

void conv_direct_input_grad(real* dinp, const real* dout, const real* weight, const ConvGeom& g, bool accumulate) {
#if CHOREO_HAVE_DIRECT
  // The input gradient is a conv of dout with the flipped, transposed kernel: Ci outputs, Co inputs.
  const index_t KK = g.KH * g.KW;
  const int KH = static_cast<int>(g.KH), KW = static_cast<int>(g.KW);
  float* wp = detail::grow_scratch(tl_wpack, g.Co * g.Ci * KK);
  pack_blocked(wp, g.Ci, g.Co, KK, tile_plan(g.W).cob,
               [&](index_t ci, index_t co, index_t k) { return weight[(co * g.Ci + ci) * KK + (KK - 1 - k)]; });
  direct_conv(dinp, dout, wp, nullptr, g.N, g.Co, g.Ci, g.H, g.W, KH, KW, KH - 1 - g.ph, KW - 1 - g.pw, accumulate, false);
#else
  (void)dinp, (void)dout, (void)weight, (void)g, (void)accumulate;
  throw std::logic_error("conv_direct_input_grad: not built (needs float and AVX-512)");
#endif
}

void conv_direct_backward(real* dinp, real* dweight, real* dbias, const real* dout, const real* inp,
                          const real* weight, const ConvGeom& g, bool overwrite_dinp, const real* inp_padded) {
#if CHOREO_HAVE_DIRECT
  if (inp_padded && g.H != 1) throw std::logic_error("conv_direct_backward: a padded input is 1-d only");
  if (dinp) conv_direct_input_grad(dinp, dout, weight, g, !overwrite_dinp);
  if (dweight)  // the bias gradient comes out of the same pass over dout
    direct_dweight(dweight, dbias, dout, inp, g.N, g.Ci, g.Co, g.H, g.W, static_cast<int>(g.KH),
                   static_cast<int>(g.KW), g.ph, g.pw, inp_padded);
  else if (dbias)
    direct_dbias(dbias, dout, g.N, g.Co, g.H * g.W);
#else
  (void)dinp, (void)dweight, (void)dbias, (void)dout, (void)inp, (void)weight, (void)g, (void)overwrite_dinp;
  (void)inp_padded;
  throw std::logic_error("conv_direct_backward: not built (needs float and AVX-512)");
#endif
}

}  // namespace choreo::kernels
