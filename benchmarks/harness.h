// The benchmark harness behind `choreo bench`: every case first validates its kernel against the
// plain reference implementation, then times it (warm-up, then ≥ 10 repetitions and ≥ 1 s),
// reporting median and min wall time, GFLOP/s where FLOPs are defined, the share of the machine's
// measured FP32 FMA peak, and how many heap allocations one steady-state repetition made.
#pragma once
#include <functional>
#include <string>
#include <vector>

namespace choreo::bench {

struct Case {
  std::string name;     // e.g. "conv2d_fwd_bwd"
  std::string shapes;   // human-readable, e.g. "x 48x32x192x96, w 32x32x3x3"
  double flops = 0;     // per repetition; 0 = not defined
  // Builds inputs (called once, before validate and timing).
  std::function<void()> setup;
  // Compares against the reference; returns "" if it agrees, else what differs.
  std::function<std::string()> validate;
  // One repetition of the timed work.
  std::function<void()> run;
  // Frees what setup built (optional).
  std::function<void()> teardown;
};

struct Result {
  std::string name, shapes;
  int threads = 1;
  int reps = 0;
  double median_ms = 0, min_ms = 0, gflops = 0, peak_pct = 0;
  long allocs_per_rep = 0;  // heap allocations (operator new + tensor cache misses) per steady-state rep
  std::string validation;   // "ok" or the failure
};

std::vector<Case>& registry();
struct Register {
  explicit Register(Case c) { registry().push_back(std::move(c)); }
};

// Register-only FMA loop on `threads` threads: the machine's FP32 peak in GFLOP/s.
double measure_fma_peak_gflops(int threads);

struct Options {
  std::string only;        // case-name filter (substring); empty = all
  int threads = 1;
  double min_seconds = 1.0;
  int min_reps = 10;
  std::string json_path;   // write results as JSON here if set
};
// Runs the selected cases, printing a table to stdout. Returns 0 if every case validated.
int run_cases(const Options& opt);

// Heap allocations counted by the global operator new hook since start.
long heap_allocations();

}  // namespace choreo::bench
