// GEMM on fixed output tiles (single-threaded Eigen inside each tile), and the matmul and linear
// kernels built on it: forward next to backward, backward adds into the gradients.
#include <algorithm>

#include "core/kernels.h"
#include "core/ops_util.h"
#ifdef _OPENMP
#include <omp.h>
#endif

namespace choreo::kernels {
namespace {

using RowMat = Eigen::Matrix<real, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using CMap = Eigen::Map<const RowMat, Eigen::Unaligned, Eigen::OuterStride<>>;
using MMap = Eigen::Map<RowMat, Eigen::Unaligned, Eigen::OuterStride<>>;

// One tile C[m0:m0+mm, n0:n0+nn]. The tile sizes depend only on (M, Nc), so the Eigen blocking — and
// with it the summation order inside each element — never depends on the thread count.
void gemm_tile(bool ta, bool tb, index_t K, const real* A, index_t lda, const real* B, index_t ldb, real* C,
               index_t ldc, bool accumulate, index_t m0, index_t mm, index_t n0, index_t nn) {
  MMap c(C + m0 * ldc + n0, mm, nn, Eigen::OuterStride<>(ldc));
  if (!accumulate) c.setZero();
  if (K == 0) return;
  // A rows m0.. : [mm, K] (row pitch lda), or (ta) stored [K, M] -> columns m0.. (row pitch lda).
  // B cols n0.. : [K, nn] (row pitch ldb), or (tb) stored [Nc, K] -> rows n0.. (row pitch ldb).
  if (!ta && !tb) {
    c.noalias() += CMap(A + m0 * lda, mm, K, Eigen::OuterStride<>(lda)) * CMap(B + n0, K, nn, Eigen::OuterStride<>(ldb));
  } else if (!ta && tb) {
    c.noalias() += CMap(A + m0 * lda, mm, K, Eigen::OuterStride<>(lda)) *
                   CMap(B + n0 * ldb, nn, K, Eigen::OuterStride<>(ldb)).transpose();
  } else if (ta && !tb) {
    c.noalias() += CMap(A + m0, K, mm, Eigen::OuterStride<>(lda)).transpose() *
                   CMap(B + n0, K, nn, Eigen::OuterStride<>(ldb));
  } else {
    c.noalias() += CMap(A + m0, K, mm, Eigen::OuterStride<>(lda)).transpose() *
                   CMap(B + n0 * ldb, nn, K, Eigen::OuterStride<>(ldb)).transpose();
  }
}

bool in_parallel() {
#ifdef _OPENMP
  return omp_in_parallel() != 0;
#else
  return true;
#endif
}

}  // namespace

void gemm_ld(bool ta, bool tb, index_t M, index_t Nc, index_t K, const real* A, index_t lda, const real* B,
             index_t ldb, real* C, index_t ldc, bool accumulate) {
  if (M <= 0 || Nc <= 0) return;
  const index_t tm = (M + kGemmTileM - 1) / kGemmTileM, tn = (Nc + kGemmTileN - 1) / kGemmTileN;
  const index_t tiles = tm * tn;
  const bool par = tiles > 1 && M * Nc * K > (index_t(1) << 18) && !in_parallel();
  (void)par;  // unused without OpenMP
  CHOREO_OMP_FOR_IF(par)
  for (index_t t = 0; t < tiles; ++t) {
    const index_t m0 = (t / tn) * kGemmTileM, n0 = (t % tn) * kGemmTileN;
    gemm_tile(ta, tb, K, A, lda, B, ldb, C, ldc, accumulate, m0, std::min(kGemmTileM, M - m0), n0,
              std::min(kGemmTileN, Nc - n0));
  }
}

void gemm(bool ta, bool tb, index_t M, index_t Nc, index_t K, const real* A, const real* B, real* C, bool accumulate) {
  gemm_ld(ta, tb, M, Nc, K, A, ta ? M : K, B, tb ? K : Nc, C, Nc, accumulate);
}

// ---- matmul ---------------------------------------------------------------------------------------
// Parallel over the batch of matrices (each out[b] belongs to one iteration); a single matrix
// parallelises over GEMM tiles instead.
void matmul_forward(real* out, const real* a, const real* b, index_t B, index_t M, index_t K, index_t Nc) {
  CHOREO_OMP_FOR_IF(B > 1 && B * M * K * Nc > (index_t(1) << 18))
  for (index_t i = 0; i < B; ++i) gemm(false, false, M, Nc, K, a + i * M * K, b + i * K * Nc, out + i * M * Nc, false);
}

void matmul_backward(real* da, real* db, const real* dout, const real* a, const real* b, index_t B, index_t M,
                     index_t K, index_t Nc) {
  CHOREO_OMP_FOR_IF(B > 1 && B * M * K * Nc > (index_t(1) << 18))
  for (index_t i = 0; i < B; ++i) {
    const real* g = dout + i * M * Nc;
    if (da) gemm(false, true, M, K, Nc, g, b + i * K * Nc, da + i * M * K, true);  // da += g · bᵀ
    if (db) gemm(true, false, K, Nc, M, a + i * M * K, g, db + i * K * Nc, true);  // db += aᵀ · g
  }
}

// ---- linear ---------------------------------------------------------------------------------------
void linear_forward(real* out, const real* inp, const real* weight, const real* bias, index_t M, index_t I,
                    index_t O) {
  gemm(false, true, M, O, I, inp, weight, out, false);  // out = inp · weightᵀ
  if (!bias) return;
  CHOREO_OMP_FOR_IF(M * O > detail::kParallelMin)
  for (index_t m = 0; m < M; ++m)
    for (index_t o = 0; o < O; ++o) out[m * O + o] += bias[o];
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
