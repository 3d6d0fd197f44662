// GEMM on fixed output tiles (single-threaded Eigen inside each tile), and the matmul and linear
// kernels built on it: forward next to backward, backward adds into the gradients.
#include <algorithm>

#include "core/kernels.h"
#include "core/ops_util.h"

namespace choreo::kernels {
namespace {

using RowMat = Eigen::Matrix<real, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using CMap = Eigen::Map<const RowMat, Eigen::Unaligned, Eigen::OuterStride<>>;
using MMap = Eigen::Map<RowMat, Eigen::Unaligned, Eigen::OuterStride<>>;

// Eigen's GEMM blocking, but with its packing buffers in this thread's grow-only scratch. Eigen's
// own product expression mallocs both packed panels (hundreds of KiB) on every call; this runs the
// same kernel with the same block sizes — so the same sums in the same order — without that.
thread_local Buffer tl_block_a, tl_block_b;
class ScratchBlocking : public Eigen::internal::level3_blocking<real, real> {
 public:
  // rows/cols/depth of the column-major product Eigen actually runs (a row-major C is its transpose).
  ScratchBlocking(index_t rows, index_t cols, index_t depth) {
    Eigen::Index kc = depth, mc = rows, nc = cols;
    Eigen::internal::computeProductBlockingSizes<real, real, 1>(kc, mc, nc, Eigen::Index(1));
    m_kc = kc, m_mc = mc, m_nc = nc;
    m_blockA = detail::grow_scratch(tl_block_a, kc * mc);
    m_blockB = detail::grow_scratch(tl_block_b, kc * nc);
  }
};

// C [mm, nn] (row pitch ldc) += A' [mm, K] · B' [K, nn]; each operand row-major with its pitch, or
// column-major when transposed. Same dispatch as Eigen's own product: tiny products (coefficient
// loops) and matrix-vector shapes (GEMV) keep the expression, which does not allocate for them.
template <int LhsOrder, int RhsOrder, typename LhsExpr, typename RhsExpr>
void gemm_add(MMap& c, const LhsExpr& lhs, const RhsExpr& rhs, const real* a, index_t lda, const real* b, index_t ldb,
              index_t mm, index_t nn, index_t K) {
  if (mm + nn + K < EIGEN_GEMM_TO_COEFFBASED_THRESHOLD || mm == 1 || nn == 1) {
    c.noalias() += lhs * rhs;
    return;
  }
  ScratchBlocking blocking(nn, mm, K);
  const index_t ldc = c.outerStride();
  Eigen::internal::general_matrix_matrix_product<Eigen::Index, real, LhsOrder, false, real, RhsOrder, false,
                                                 Eigen::RowMajor, 1>::run(mm, nn, K, a, lda, b, ldb, c.data(), 1, ldc,
                                                                          real(1), blocking, nullptr);
}

// One tile C[m0:m0+mm, n0:n0+nn]. The tile sizes depend only on (M, Nc), so the Eigen blocking — and
// with it the summation order inside each element — never depends on the thread count.
void gemm_tile(bool ta, bool tb, index_t K, const real* A, index_t lda, const real* B, index_t ldb, real* C,
               index_t ldc, bool accumulate, index_t m0, index_t mm, index_t n0, index_t nn) {
  MMap c(C + m0 * ldc + n0, mm, nn, Eigen::OuterStride<>(ldc));
  if (!accumulate) c.setZero();
  if (K == 0) return;
  // A rows m0.. : [mm, K] (row pitch lda), or (ta) stored [K, M] -> columns m0.. (row pitch lda).
  // B cols n0.. : [K, nn] (row pitch ldb), or (tb) stored [Nc, K] -> rows n0.. (row pitch ldb).
  constexpr int R = Eigen::RowMajor, Cm = Eigen::ColMajor;
  if (!ta && !tb) {
    const real *a = A + m0 * lda, *b = B + n0;
    gemm_add<R, R>(c, CMap(a, mm, K, Eigen::OuterStride<>(lda)), CMap(b, K, nn, Eigen::OuterStride<>(ldb)), a, lda, b,
                   ldb, mm, nn, K);
  } else if (!ta && tb) {
    const real *a = A + m0 * lda, *b = B + n0 * ldb;
    gemm_add<R, Cm>(c, CMap(a, mm, K, Eigen::OuterStride<>(lda)), CMap(b, nn, K, Eigen::OuterStride<>(ldb)).transpose(),
                    a, lda, b, ldb, mm, nn, K);
  } else if (ta && !tb) {
    const real *a = A + m0, *b = B + n0;
    gemm_add<Cm, R>(c, CMap(a, K, mm, Eigen::OuterStride<>(lda)).transpose(), CMap(b, K, nn, Eigen::OuterStride<>(ldb)),
                    a, lda, b, ldb, mm, nn, K);
  } else {
    const real *a = A + m0, *b = B + n0 * ldb;
    gemm_add<Cm, Cm>(c, CMap(a, K, mm, Eigen::OuterStride<>(lda)).transpose(),
                     CMap(b, nn, K, Eigen::OuterStride<>(ldb)).transpose(), a, lda, b, ldb, mm, nn, K);
  }
}

}  // namespace

void gemm_ld(bool ta, bool tb, index_t M, index_t Nc, index_t K, const real* A, index_t lda, const real* B,
             index_t ldb, real* C, index_t ldc, bool accumulate) {
  if (M <= 0 || Nc <= 0) return;
  const index_t tm = (M + kGemmTileM - 1) / kGemmTileM, tn = (Nc + kGemmTileN - 1) / kGemmTileN;
  const index_t tiles = tm * tn;
  const bool par = tiles > 1 && M * Nc * K > (index_t(1) << 18);  // inside a parallel region: serial
  detail::parallel_for(par, tiles, [&](index_t t) {
    const index_t m0 = (t / tn) * kGemmTileM, n0 = (t % tn) * kGemmTileN;
    gemm_tile(ta, tb, K, A, lda, B, ldb, C, ldc, accumulate, m0, std::min(kGemmTileM, M - m0), n0,
              std::min(kGemmTileN, Nc - n0));
  });
}

void gemm(bool ta, bool tb, index_t M, index_t Nc, index_t K, const real* A, const real* B, real* C, bool accumulate) {
  gemm_ld(ta, tb, M, Nc, K, A, ta ? M : K, B, tb ? K : Nc, C, Nc, accumulate);
}

// ---- matmul ---------------------------------------------------------------------------------------
// Parallel over the batch of matrices (each out[b] belongs to one iteration); a single matrix
// parallelises over GEMM tiles instead.
void matmul_forward(real* out, const real* a, const real* b, index_t B, index_t M, index_t K, index_t Nc) {
  detail::parallel_for(B > 1 && B * M * K * Nc > (index_t(1) << 18), B, [&](index_t i) {
    gemm(false, false, M, Nc, K, a + i * M * K, b + i * K * Nc, out + i * M * Nc, false);
  });
}

void matmul_backward(real* da, real* db, const real* dout, const real* a, const real* b, index_t B, index_t M,
                     index_t K, index_t Nc) {
  detail::parallel_for(B > 1 && B * M * K * Nc > (index_t(1) << 18), B, [&](index_t i) {
    const real* g = dout + i * M * Nc;
    if (da) gemm(false, true, M, K, Nc, g, b + i * K * Nc, da + i * M * K, true);  // da += g · bᵀ
    if (db) gemm(true, false, K, Nc, M, a + i * M * K, g, db + i * K * Nc, true);  // db += aᵀ · g
  });
}

// ---- linear ---------------------------------------------------------------------------------------
void linear_forward(real* out, const real* inp, const real* weight, const real* bias, index_t M, index_t I,
                    index_t O) {
  gemm(false, true, M, O, I, inp, weight, out, false);  // out = inp · weightᵀ
  if (!bias) return;
  detail::parallel_for(M * O > detail::kParallelMin, M, [&](index_t m) {
    for (index_t o = 0; o < O; ++o) out[m * O + o] += bias[o];
  });
}

void linear_backward(real* dinp, real* dweight, real* dbias, const real* dout, const real* inp, const real* weight,
                     index_t M, index_t I, index_t O) {
  if (dinp) gemm(false, false, M, I, O, dout, weight, dinp, true);    // dinp += dout · weight
  if (dweight) gemm(true, false, O, I, M, dout, inp, dweight, true);  // dweight += doutᵀ · inp (sums over M)
  if (dbias)  // column sums in ascending row order
    for (index_t m = 0; m < M; ++m)
      for (index_t o = 0; o < O; ++o) dbias[o] += dout[m * O + o];
}

}  // namespace choreo::kernels
