// `choreo bench`: the CPU hot loops, validated then timed (benchmarks/harness.h).
#include <iostream>

#include "apps/cli.h"
#include "benchmarks/harness.h"

namespace {
int run_bench(const std::vector<std::string>& argv) {
  choreo::cli::Args args("bench", "Validate each kernel against its reference, then time it.");
  args.option("--case", "NAME", "run the cases whose name contains NAME")
      .option("--skip", "A,B", "leave out the cases whose name contains A or B ...")
      .option("--threads", "N", "OpenMP threads", "1")
      .option("--json", "FILE", "also write the results as JSON")
      .option("--min-seconds", "S", "time each case for at least S seconds", "1")
      .option("--min-reps", "N", "time each case for at least N repetitions", "10")
      .option("--steps", "N", "training-step cases: run exactly N steps from the seed (no warm-up)", "0")
      .option("--seed", "S", "seed for inputs and initial weights", "0")
      .option("--save-params", "FILE", "write the training cases' parameters afterwards (safetensors)")
      .flag("--list", "list the cases and exit");
  if (!args.parse(argv)) return 0;
  if (args.has("--list")) {
    for (const auto& c : choreo::bench::registry())
      std::cout << c.name << "\t" << c.shapes << (c.is_training() ? "\t[training step]" : "") << "\n";
    return 0;
  }
  choreo::bench::Options opt;
  opt.only = args.get("--case");
  for (std::string rest = args.get("--skip"); !rest.empty();) {
    const size_t comma = rest.find(',');
    opt.skip.push_back(rest.substr(0, comma));
    rest = comma == std::string::npos ? "" : rest.substr(comma + 1);
  }
  opt.threads = args.get_int("--threads", 1, 256);
  opt.json_path = args.get("--json");
  opt.min_seconds = args.get_double("--min-seconds", 0, 3600);
  opt.min_reps = args.get_int("--min-reps", 1, 100000);
  opt.steps = args.get_int("--steps", 0, 1000000);
  opt.seed = static_cast<std::uint64_t>(args.get_int("--seed", 0, 2147483647));
  opt.save_params = args.get("--save-params");
  if (!opt.save_params.empty() && opt.steps == 0)
    throw choreo::cli::UsageError("--save-params needs --steps N (a fixed number of training steps)");
  return choreo::bench::run_cases(opt);
}
}  // namespace

CHOREO_COMMAND("bench", "benchmark the CPU hot loops (validated against references)", run_bench);
