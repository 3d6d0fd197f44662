// `choreo eval-beats --ref A --est B`: mir_eval's beat metrics of estimated against reference beats.
#include <cstdio>

#include "apps/cli.h"
#include "audio/beat_eval.h"
#include "audio/times_io.h"

namespace {
using namespace choreo::audio;

int run_eval_beats(const std::vector<std::string>& argv) {
  choreo::cli::Args args("eval-beats",
                         "Score estimated beats against reference beats with mir_eval's definitions: F-measure\n"
                         "(+-70 ms), Cemgil (sigma 40 ms), P-score, CMLc/CMLt/AMLc/AMLt. Files hold one time (s) per line.");
  args.option("--ref", "FILE", "reference (annotated) beats")
      .option("--est", "FILE", "estimated beats")
      .option("--skip", "SECONDS", "ignore beats before this time (mir_eval.beat.evaluate uses 5)", "0");
  if (!args.parse(argv)) return 0;
  if (!args.has("--ref") || !args.has("--est")) throw choreo::cli::UsageError("both --ref and --est are required");
  const double skip = args.get_double("--skip", 0, 1e6);
  const auto ref = trim_before(read_times(args.get("--ref")), skip);
  const auto est = trim_before(read_times(args.get("--est"), choreo::audio::EmptyTimes::allow), skip);  // a silent song may have no beats
  const BeatScores s = evaluate_beats(ref, est);
  std::printf("F-measure %.4f\nCemgil %.4f\nCemgil-best %.4f\nP-score %.4f\nCMLc %.4f\nCMLt %.4f\nAMLc %.4f\nAMLt %.4f\n",
              s.f_measure, s.cemgil, s.cemgil_best, s.p_score, s.cml_c, s.cml_t, s.aml_c, s.aml_t);
  return 0;
}
}  // namespace

CHOREO_COMMAND("eval-beats", "score beats against a reference (mir_eval metrics)", run_eval_beats);
