// Internal helpers shared by the ops_*.cpp and kernels_*.cpp files (not public API): the parallel
// loop (OpenMP, or plain in the OpenMP-off build), dim normalisation, and small error helpers.
#pragma once
#include <stdexcept>
#include <string>

#include "core/tensor.h"
#ifdef _OPENMP
#include <omp.h>
#endif

namespace choreo::detail {

// Below this many elements an elementwise loop stays on one thread (forking costs more).
constexpr index_t kParallelMin = index_t(1) << 15;

// body(i) for i in [0, n): split over the OpenMP threads (static schedule: each output still comes
// from exactly one iteration) when `parallel` holds and there is a second thread to use; otherwise a
// plain loop that does not enter an OpenMP region at all — libgomp mallocs (and frees) a team for
// every region that ends up running on one thread, which would put a heap allocation in every op.
template <class Body>
inline void parallel_for(bool parallel, index_t n, Body&& body) {
#ifdef _OPENMP
  if (parallel && n > 1 && omp_get_max_threads() > 1 && !omp_in_parallel()) {
#pragma omp parallel for schedule(static)
    for (index_t i = 0; i < n; ++i) body(i);
    return;
  }
#else
  (void)parallel;
#endif
  for (index_t i = 0; i < n; ++i) body(i);
}

// The first n elements of a per-thread scratch buffer that only grows: reallocated (uninitialised)
// only when it is smaller than n, so a training loop, which asks for the same sizes every step,
// allocates nothing once warm.
inline real* grow_scratch(Buffer& b, index_t n) {
  if (b.size() < n) b = Buffer(n);
  return b.data();
}

// Maps a possibly negative dim into [0, ndim); throws naming the op and the shape otherwise.
inline int normalize_dim(const char* op, int dim, const Shape& s) {
  const int nd = s.ndim;
  const int d = dim < 0 ? dim + nd : dim;
  if (d < 0 || d >= nd)
    throw std::invalid_argument(std::string(op) + ": dim " + std::to_string(dim) + " out of range for shape " +
                                s.str());
  return d;
}

inline void require(bool ok, const char* op, const std::string& what) {
  if (!ok) throw std::invalid_argument(std::string(op) + ": " + what);
}

// Product of dims [from, to) of s.
inline index_t dims_product(const Shape& s, int from, int to) {
  index_t p = 1;
  for (int i = from; i < to; ++i) p *= s[i];
  return p;
}

}  // namespace choreo::detail
