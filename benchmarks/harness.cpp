// Runs benchmark cases: validate, warm up, time, report (see harness.h).
#include "benchmarks/harness.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>

#include <nlohmann/json.hpp>

#include "core/alloc.h"
#include "core/io.h"
#ifdef _OPENMP
#include <omp.h>
#endif

namespace choreo::bench {

std::vector<Case>& registry() {
  static std::vector<Case> cases;
  return cases;
}

namespace {

long allocations_now() { return heap_allocations() + alloc_stats().system_allocs; }

Result time_case(Case& c, const Options& opt, double peak) {
  Result r;
  r.name = c.name;
  r.shapes = c.shapes;
  r.threads = opt.threads;
  if (c.setup) c.setup();
  r.validation = c.validate ? c.validate() : std::string("no reference");
  if (r.validation.empty()) r.validation = "ok";
  if (r.validation != "ok") {
    if (c.teardown) c.teardown();
    return r;
  }
  c.run();  // warm-up: first-touch pages, fill the tensor cache
  c.run();
  const long a0 = allocations_now();
  c.run();
  r.allocs_per_rep = allocations_now() - a0;
  std::vector<double> ms;
  const auto start = std::chrono::steady_clock::now();
  while (static_cast<int>(ms.size()) < opt.min_reps ||
         std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() < opt.min_seconds) {
    const auto t0 = std::chrono::steady_clock::now();
    c.run();
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    if (ms.size() >= 1000) break;
  }
  std::vector<double> sorted = ms;
  std::sort(sorted.begin(), sorted.end());
  r.reps = static_cast<int>(ms.size());
  r.median_ms = sorted[sorted.size() / 2];
  r.min_ms = sorted.front();
  if (c.flops > 0) {
    r.gflops = c.flops / (r.median_ms * 1e-3) / 1e9;
    r.peak_pct = peak > 0 ? 100.0 * r.gflops / peak : 0;
  }
  if (c.teardown) c.teardown();
  return r;
}

}  // namespace

int run_cases(const Options& opt) {
#ifdef _OPENMP
  omp_set_num_threads(opt.threads);
#endif
  const double peak = measure_fma_peak_gflops(opt.threads);
  std::printf("FP32 FMA peak (register-only loop, %d thread%s): %.1f GFLOP/s\n\n", opt.threads,
              opt.threads == 1 ? "" : "s", peak);
  std::printf("%-28s %-40s %9s %9s %8s %6s %7s  %s\n", "case", "shapes", "median_ms", "min_ms", "GFLOP/s", "peak%",
              "allocs", "check");
  std::vector<Result> results;
  int failures = 0;
  for (Case& c : registry()) {
    if (!opt.only.empty() && c.name.find(opt.only) == std::string::npos) continue;
    Result r = time_case(c, opt, peak);
    if (r.validation != "ok") failures++;
    std::printf("%-28s %-40s %9.3f %9.3f %8.1f %6.1f %7ld  %s\n", r.name.c_str(), r.shapes.c_str(), r.median_ms,
                r.min_ms, r.gflops, r.peak_pct, r.allocs_per_rep, r.validation.c_str());
    std::fflush(stdout);
    results.push_back(r);
  }
  if (results.empty()) {
    std::fprintf(stderr, "choreo bench: no case matches '%s' (see --list)\n", opt.only.c_str());
    return 2;
  }
  if (!opt.json_path.empty()) {
    nlohmann::json j;
    j["fma_peak_gflops"] = peak;
    j["threads"] = opt.threads;
    for (const Result& r : results)
      j["cases"].push_back({{"name", r.name}, {"shapes", r.shapes}, {"threads", r.threads}, {"reps", r.reps},
                            {"median_ms", r.median_ms}, {"min_ms", r.min_ms}, {"gflops", r.gflops},
                            {"peak_pct", r.peak_pct}, {"allocs_per_rep", r.allocs_per_rep},
                            {"validation", r.validation}});
    write_file_atomic(opt.json_path, j.dump(1) + "\n");
  }
  return failures ? 1 : 0;
}

}  // namespace choreo::bench
