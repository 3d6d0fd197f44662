// Sets the OpenMP thread count for a scope and restores it afterwards (tests that compare results
// or allocations at 1 and 2 threads). A no-op in the OpenMP-off build.
#pragma once
#ifdef _OPENMP
#include <omp.h>
#endif

namespace choreo::test {

struct ThreadScope {
  explicit ThreadScope(int n) {
#ifdef _OPENMP
    prev = omp_get_max_threads();
    omp_set_num_threads(n);
#else
    (void)n;
#endif
  }
  ~ThreadScope() {
#ifdef _OPENMP
    omp_set_num_threads(prev);
#endif
  }
  ThreadScope(const ThreadScope&) = delete;
  ThreadScope& operator=(const ThreadScope&) = delete;
  int prev = 1;
};

}  // namespace choreo::test
