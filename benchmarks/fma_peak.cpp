// The machine's FP32 FMA peak: independent FMA chains kept in registers (no memory traffic), so
// the loop runs at the core's FMA throughput. 16 chains hide the FMA latency on current x86 cores.
#include <chrono>

#include "benchmarks/harness.h"
#ifdef _OPENMP
#include <omp.h>
#endif
#if defined(__AVX512F__) || defined(__AVX2__)
#include <immintrin.h>
#endif

namespace choreo::bench {
namespace {

double fma_loop_flops(long iters) {
#if defined(__AVX512F__)
  constexpr int kLanes = 16;
  __m512 acc[16];
  const __m512 b = _mm512_set1_ps(0.999999f), c = _mm512_set1_ps(1e-7f);
  for (int i = 0; i < 16; ++i) acc[i] = _mm512_set1_ps(static_cast<float>(i));
  for (long it = 0; it < iters; ++it)
    for (int i = 0; i < 16; ++i) acc[i] = _mm512_fmadd_ps(acc[i], b, c);
  float sink = 0;
  for (int i = 0; i < 16; ++i) sink += _mm512_reduce_add_ps(acc[i]);
#elif defined(__AVX2__)
  constexpr int kLanes = 8;
  __m256 acc[16];
  const __m256 b = _mm256_set1_ps(0.999999f), c = _mm256_set1_ps(1e-7f);
  for (int i = 0; i < 16; ++i) acc[i] = _mm256_set1_ps(static_cast<float>(i));
  for (long it = 0; it < iters; ++it)
    for (int i = 0; i < 16; ++i) acc[i] = _mm256_fmadd_ps(acc[i], b, c);
  alignas(32) float buf[8];
  float sink = 0;
  for (int i = 0; i < 16; ++i) {
    _mm256_store_ps(buf, acc[i]);
    for (float v : buf) sink += v;
  }
#else
  constexpr int kLanes = 1;
  float acc[16];
  for (int i = 0; i < 16; ++i) acc[i] = static_cast<float>(i);
  for (long it = 0; it < iters; ++it)
    for (int i = 0; i < 16; ++i) acc[i] = acc[i] * 0.999999f + 1e-7f;
  float sink = 0;
  for (float v : acc) sink += v;
#endif
  volatile float keep = sink;  // keep the chains alive
  (void)keep;
  return static_cast<double>(iters) * 16 * kLanes * 2;
}

}  // namespace

double measure_fma_peak_gflops(int threads) {
  const long iters = 20000000;
  double best = 0;
  for (int rep = 0; rep < 3; ++rep) {
    const auto t0 = std::chrono::steady_clock::now();
    double flops = 0;
#ifdef _OPENMP
#pragma omp parallel num_threads(threads) reduction(+ : flops)
#endif
    flops += fma_loop_flops(iters);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    best = std::max(best, flops / s / 1e9);
  }
  return best;
}

}  // namespace choreo::bench
