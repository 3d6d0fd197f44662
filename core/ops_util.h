// Internal helpers shared by the ops_*.cpp and kernels_*.cpp files (not public API): an OpenMP
// pragma that disappears in the OpenMP-off build, dim normalisation, and small error helpers.
#pragma once
#include <stdexcept>
#include <string>

#include "core/tensor.h"

#define CHOREO_PRAGMA(x) _Pragma(#x)
#ifdef _OPENMP
// Static schedule only: iteration i always lands in the same place of the loop order, and every
// parallel loop in choreo writes each output from exactly one iteration (split by output).
#define CHOREO_OMP_FOR_IF(cond) CHOREO_PRAGMA(omp parallel for schedule(static) if (cond))
#else
#define CHOREO_OMP_FOR_IF(cond)
#endif

namespace choreo::detail {

// Below this many elements an elementwise loop stays on one thread (forking costs more).
constexpr index_t kParallelMin = index_t(1) << 15;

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
