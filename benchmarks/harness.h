// The benchmark harness behind `choreo bench`: every case first validates its kernel against the
// plain reference implementation, then times it (warm-up, then ≥ 10 repetitions and ≥ 1 s),
// reporting median and min wall time, GFLOP/s where FLOPs are defined, the share of the machine's
// measured FP32 FMA peak, and how many heap allocations one steady-state repetition made.
//
// Training-step cases (Case::params set) can instead run exactly --steps N steps from --seed S and
// write their parameters afterwards (--save-params FILE), so runs at 1 and 2 threads can be compared
// byte for byte.
#pragma once
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/optim.h"  // NamedTensors

namespace choreo::bench {

// What a case's setup may read.
struct Context {
  std::uint64_t seed = 0;  // seeds the case's inputs and initial weights
};

struct Case {
  std::string name;     // e.g. "conv2d_fwd_bwd"
  std::string shapes;   // human-readable, e.g. "x 48x32x192x96, w 32x32x3x3"
  double flops = 0;     // per repetition; 0 = not defined
  // Builds inputs (called before validate, and again before timing for training cases).
  std::function<void(const Context&)> setup;
  // Compares against the reference; returns "" if it agrees, else what differs.
  std::function<std::string()> validate;
  // One repetition of the timed work.
  std::function<void()> run;
  // Frees what setup built (optional).
  std::function<void()> teardown;
  // Training-step cases: the trained parameters (for --save-params). Empty for kernels.
  std::function<NamedTensors()> params;
  bool is_training() const { return static_cast<bool>(params); }
};

struct Result {
  std::string name, shapes;
  int threads = 1;
  int reps = 0;
  double median_ms = 0, min_ms = 0, gflops = 0, peak_pct = 0;
  long allocs_per_rep = -1;         // heap allocations (malloc family) per steady-state rep (-1: not measured)
  long tensor_cache_misses = -1;    // tensor-storage cache misses per steady-state rep
  std::string validation;           // "ok" or the failure
};

std::vector<Case>& registry();
struct Register {
  explicit Register(Case c) { registry().push_back(std::move(c)); }
};

// Register-only FMA loop on `threads` threads: the machine's FP32 peak in GFLOP/s.
double measure_fma_peak_gflops(int threads);

struct Options {
  std::string only;        // case-name filter (substring); empty = all
  std::vector<std::string> skip;  // cases whose name contains any of these are left out
  int threads = 1;
  double min_seconds = 1.0;
  int min_reps = 10;
  int steps = 0;           // > 0: training cases run exactly this many steps (no warm-up), kernels as usual
  std::uint64_t seed = 0;
  std::string save_params; // write every training case's parameters here ("<case>/<param>" names)
  std::string json_path;   // write results as JSON here if set
};
// Runs the selected cases, printing a table to stdout. Returns 0 if every case validated.
int run_cases(const Options& opt);

// Heap allocations (malloc, calloc, realloc, aligned allocations — operator new included) since start.
long heap_allocations();
void trace_allocations(bool on);  // backtraces of allocations while on, if CHOREO_ALLOC_TRACE=1

}  // namespace choreo::bench
