// `choreo eval-cau`: the stage-1 protocol in one command — k-fold cross-validation by whole dance,
// corpus BLEU-4 of generated CAU sequences against the experts', beside a music-blind bigram and a
// music-swap control (apps/method/eval_stage1.h). Prints a table, writes JSON and Markdown.
#include <iostream>
#include <sstream>

#include "apps/activation_args.h"
#include "apps/cli.h"
#include "apps/stage1_args.h"
#include "apps/method/corpus.h"
#include "apps/method/eval_stage1.h"
#include "core/io.h"

using namespace choreo;
using namespace choreo::method;

namespace {

int run_eval_cau(const std::vector<std::string>& argv) {
  cli::Args args("eval-cau",
                 "Cross-validate stage 1: for each of K folds (whole dances, stratified by type) train the CAU\n"
                 "predictor on the other folds, generate over each held-out dance's own music, and score corpus\n"
                 "BLEU-4 against the expert's sequence — beside a music-blind bigram and the same model fed\n"
                 "another song of the type.");
  args.option("--data", "DIR", "the ChoreoNet data folder", "../shared/data/choreonet")
      .option("--cache", "DIR", "feature cache folder", "build/feature-cache")
      .option("--folds", "K", "cross-validation folds", "5")
      .option("--samples", "N", "seeded samples per dance for the sampled rows", "5")
      .option("--temperature", "X", "the sampled rows' temperature over the top-k", "0.7")
      .option("--top-k", "K", "the sampled rows' top-k", "5")
      .flag("--repeat", "let generation repeat a unit back to back, as the experts sometimes do")
      .flag("--snap-beats", "centre the training windows on the tracked beats nearest the annotated grid")
      .flag("--baselines", "also train the paper's non-recurrent and one-to-one models on the same folds")
      .option("--json", "FILE", "write the full report as JSON")
      .option("--markdown", "FILE", "write the tables as Markdown")
      .threads("2", "OpenMP threads (results are identical at any count)");
  app::add_stage1_recipe_options(args);  // --seed S: fold k trains with seed S + k - 1
  cli::add_activation_options(args);
  if (!args.parse(argv)) return 0;
  Stage1EvalOptions opt;
  opt.folds = args.get_int("--folds", 2, 100);
  opt.samples = args.get_int("--samples", 1, 1000);
  opt.temperature = args.get_double("--temperature", 1e-3, 100);
  opt.top_k = args.get_int("--top-k", 1, 100000);
  const app::Stage1Recipe recipe = app::read_stage1_recipe(args);
  opt.train = recipe.train;
  opt.model = recipe.model;
  opt.length = recipe.length;
  opt.baselines = args.has("--baselines");
  opt.repeat = args.has("--repeat");
  opt.snap_to_beats = args.has("--snap-beats");

  cli::LoadedActivations networks;
  const FrontEnd front_end = cli::stage1_front_end(args, &networks);
  const Stage1Corpus corpus = load_stage1_corpus(args.get("--data"), args.get("--cache"), front_end);
  const Stage1EvalReport rep = evaluate_stage1_protocol(corpus, opt);
  std::ostringstream cmd;
  cmd << "choreo eval-cau";
  for (const std::string& a : argv) cmd << ' ' << a;
  const std::string md = stage1_report_markdown(rep, cmd.str());
  std::cout << md;
  if (args.has("--json")) write_file_atomic(args.get("--json"), stage1_report_json(rep));
  if (args.has("--markdown")) write_file_atomic(args.get("--markdown"), md);
  return 0;
}

}  // namespace

CHOREO_COMMAND("eval-cau", "cross-validate stage 1 (BLEU-4 vs a bigram and a music-swap control)", run_eval_cau);
