// `choreo version`: what was built and how (architecture flags, threads).
#include <iostream>

#include "apps/cli.h"
#ifdef _OPENMP
#include <omp.h>
#endif

namespace {
int run_version(const std::vector<std::string>& argv) {
  choreo::cli::Args args("version", "Print the build configuration.");
  if (!args.parse(argv)) return 0;
  std::cout << "choreo 0.1\n";
#ifdef __AVX512F__
  std::cout << "simd: avx512\n";
#elif defined(__AVX2__)
  std::cout << "simd: avx2\n";
#else
  std::cout << "simd: baseline\n";
#endif
#ifdef _OPENMP
  std::cout << "openmp: on, max threads " << omp_get_max_threads() << "\n";
#else
  std::cout << "openmp: off\n";
#endif
  return 0;
}
}  // namespace

CHOREO_COMMAND("version", "print the build configuration", run_version);
