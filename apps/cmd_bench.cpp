// `choreo bench`: the CPU hot loops, validated then timed (benchmarks/harness.h).
#include <iostream>

#include "apps/cli.h"
#include "benchmarks/harness.h"

namespace {
int run_bench(const std::vector<std::string>& argv) {
  choreo::cli::Args args("bench", "Validate each kernel against its reference, then time it.");
  args.option("--case", "NAME", "run the cases whose name contains NAME")
      .option("--threads", "N", "OpenMP threads", "1")
      .option("--json", "FILE", "also write the results as JSON")
      .option("--min-seconds", "S", "time each case for at least S seconds", "1")
      .flag("--list", "list the cases and exit");
  if (!args.parse(argv)) return 0;
  if (args.has("--list")) {
    for (const auto& c : choreo::bench::registry()) std::cout << c.name << "\t" << c.shapes << "\n";
    return 0;
  }
  choreo::bench::Options opt;
  opt.only = args.get("--case");
  opt.threads = args.get_int("--threads", 1, 256);
  opt.json_path = args.get("--json");
  opt.min_seconds = args.get_double("--min-seconds", 0, 3600);
  return choreo::bench::run_cases(opt);
}
}  // namespace

CHOREO_COMMAND("bench", "benchmark the CPU hot loops (validated against references)", run_bench);
