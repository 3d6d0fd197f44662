// Runs benchmark cases: validate, warm up, time, report (see harness.h).
#include "benchmarks/harness.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>

#include <nlohmann/json.hpp>

#include "core/alloc.h"
#include "core/io.h"
#include "core/safetensors.h"
#ifdef _OPENMP
#include <omp.h>
#endif

namespace choreo::bench {

std::vector<Case>& registry() {
  static std::vector<Case> cases;
  return cases;
}

namespace {

double now_ms() {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// One repetition, counting heap allocations (malloc family, which operator new uses too) and tensor-cache misses it caused.
double run_counted(Case& c, long& news, long& misses) {
  const long a0 = heap_allocations(), m0 = alloc_stats().system_allocs;
  const double t0 = now_ms();
  trace_allocations(true);
  c.run();
  trace_allocations(false);
  const double t = now_ms() - t0;
  news = heap_allocations() - a0;
  misses = alloc_stats().system_allocs - m0;
  return t;
}

Result time_case(Case& c, const Options& opt, double peak, NamedTensors& saved) {
  Result r;
  r.name = c.name;
  r.shapes = c.shapes;
  r.threads = opt.threads;
  Context ctx;
  ctx.seed = opt.seed;
  if (c.setup) c.setup(ctx);
  r.validation = c.validate ? c.validate() : std::string("no reference");
  if (r.validation.empty()) r.validation = "ok";
  if (r.validation != "ok") {
    if (c.teardown) c.teardown();
    return r;
  }
  // Validation may have trained: start the timed run from a fresh, seeded state.
  if (c.is_training() && c.setup) c.setup(ctx);
  std::vector<double> ms;
  if (c.is_training() && opt.steps > 0) {
    // Exactly `steps` steps, every one timed (the first includes first-touch costs). Allocations are
    // counted on the last step (the steady state, when steps >= 3).
    for (int s = 0; s < opt.steps; ++s) {
      long news = 0, misses = 0;
      ms.push_back(run_counted(c, news, misses));
      if (s == opt.steps - 1 && opt.steps >= 3) r.allocs_per_rep = news, r.tensor_cache_misses = misses;
    }
  } else {
    c.run();  // warm-up: first-touch pages, fill the tensor cache
    c.run();
    run_counted(c, r.allocs_per_rep, r.tensor_cache_misses);
    const double start = now_ms();
    while (static_cast<int>(ms.size()) < opt.min_reps || now_ms() - start < opt.min_seconds * 1e3) {
      const double t0 = now_ms();
      c.run();
      ms.push_back(now_ms() - t0);
      if (ms.size() >= 1000) break;
    }
  }
  std::vector<double> sorted = ms;
  std::sort(sorted.begin(), sorted.end());
  r.reps = static_cast<int>(ms.size());
  const size_t n = sorted.size();
  r.median_ms = n % 2 ? sorted[n / 2] : 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]);
  r.min_ms = sorted.front();
  if (c.flops > 0) {
    r.gflops = c.flops / (r.median_ms * 1e-3) / 1e9;
    r.peak_pct = peak > 0 ? 100.0 * r.gflops / peak : 0;
  }
  if (c.is_training() && !opt.save_params.empty())
    for (auto& [pname, t] : c.params()) saved.push_back({c.name + "/" + pname, t.detach()});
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
  std::printf("%-30s %-44s %5s %10s %10s %8s %6s %7s %6s  %s\n", "case", "shapes", "reps", "median_ms", "min_ms",
              "GFLOP/s", "peak%", "allocs", "cache", "check");
  std::vector<Result> results;
  NamedTensors saved;
  int failures = 0;
  for (Case& c : registry()) {
    if (!opt.only.empty() && c.name.find(opt.only) == std::string::npos) continue;
    if (std::any_of(opt.skip.begin(), opt.skip.end(),
                    [&](const std::string& s) { return !s.empty() && c.name.find(s) != std::string::npos; }))
      continue;
    Result r = time_case(c, opt, peak, saved);
    if (r.validation != "ok") failures++;
    std::printf("%-30s %-44s %5d %10.3f %10.3f %8.1f %6.1f %7ld %6ld  %s\n", r.name.c_str(), r.shapes.c_str(), r.reps,
                r.median_ms, r.min_ms, r.gflops, r.peak_pct, r.allocs_per_rep, r.tensor_cache_misses,
                r.validation.c_str());
    std::fflush(stdout);
    results.push_back(r);
  }
  if (results.empty()) {
    std::fprintf(stderr, "choreo bench: no case matches '%s' (see --list)\n", opt.only.c_str());
    return 2;
  }
  if (!opt.save_params.empty()) {
    if (saved.empty()) {
      std::fprintf(stderr, "choreo bench: --save-params %s: no training-step case was run\n", opt.save_params.c_str());
      return 2;
    }
    // No thread count in the metadata: files from runs at different thread counts must compare equal.
    save_safetensors(opt.save_params, saved, {{"seed", std::to_string(opt.seed)}, {"steps", std::to_string(opt.steps)}});
  }
  if (!opt.json_path.empty()) {
    nlohmann::json j;
    j["fma_peak_gflops"] = peak;
    j["threads"] = opt.threads;
    j["seed"] = opt.seed;
    j["steps"] = opt.steps;
    j["cases"] = nlohmann::json::array();
    for (const Result& r : results)
      j["cases"].push_back({{"name", r.name}, {"shapes", r.shapes}, {"threads", r.threads}, {"reps", r.reps},
                            {"median_ms", r.median_ms}, {"min_ms", r.min_ms}, {"gflops", r.gflops},
                            {"peak_pct", r.peak_pct}, {"allocs_per_rep", r.allocs_per_rep},
                            {"tensor_cache_misses_per_rep", r.tensor_cache_misses},
                            {"validation", r.validation}});
    write_file_atomic(opt.json_path, j.dump(1) + "\n");
  }
  return failures ? 1 : 0;
}

}  // namespace choreo::bench
