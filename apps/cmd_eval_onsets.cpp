// `choreo eval-onsets --ref A --est B`: onset F-measure, precision and recall (mir_eval, +-50 ms).
#include <cstdio>

#include "apps/cli.h"
#include "audio/beat_eval.h"
#include "audio/times_io.h"

namespace {
using namespace choreo::audio;

int run_eval_onsets(const std::vector<std::string>& argv) {
  choreo::cli::Args args("eval-onsets", "Score estimated onsets against reference onsets (mir_eval.onset.f_measure).");
  args.option("--ref", "FILE", "reference onsets, one time (s) per line")
      .option("--est", "FILE", "estimated onsets")
      .option("--window", "SECONDS", "matching tolerance", "0.05");
  if (!args.parse(argv)) return 0;
  if (!args.has("--ref") || !args.has("--est")) throw choreo::cli::UsageError("both --ref and --est are required");
  const double w = args.get_double("--window", 0.001, 1.0);
  const PRF s = evaluate_onsets(read_times(args.get("--ref")), read_times(args.get("--est"), choreo::audio::EmptyTimes::allow), w);
  std::printf("F-measure %.4f\nPrecision %.4f\nRecall %.4f\n", s.f_measure, s.precision, s.recall);
  return 0;
}
}  // namespace

CHOREO_COMMAND("eval-onsets", "score onsets against a reference (F, P, R at +-50 ms)", run_eval_onsets);
