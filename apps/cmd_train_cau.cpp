// `choreo train-cau`: trains the stage-1 CAU predictor on the expert choreographies and their music.
#include <iostream>

#include "apps/activation_args.h"
#include "apps/cli.h"
#include "apps/stage1_args.h"
#include "apps/train_resume.h"
#include "apps/method/corpus.h"
#include "apps/method/stage1.h"
#include "apps/method/stage1_weights.h"

using namespace choreo;
using namespace choreo::method;
using choreo::app::add_stage1_recipe_options;

namespace {

int run_train_cau(const std::vector<std::string>& given) {
  const std::vector<std::string> argv = app::resumed_command_line("train-cau", given);
  cli::Args args("train-cau",
                 "Train the stage-1 CAU predictor (teacher forcing, RMSprop) on the ChoreoNet expert dances.\n"
                 "One dance of each type with music is held out for validation.");
  args.option("--data", "DIR", "the ChoreoNet data folder (choreography/, music/, movement_interval.csv)",
              "../shared/data/choreonet")
      .option("-o", "FILE", "where to write the weights (safetensors)", "cau.safetensors")
      .threads("2", "OpenMP threads (results are identical at any count)")
      .option("--cache", "DIR", "feature cache folder", "build/feature-cache")
      .flag("--snap-beats", "centre the training windows on the tracked beats nearest the annotated grid")
      .option("--log", "FILE", "write one JSON line per epoch (epoch, step, train_nll, val_nll, lr)");
  add_stage1_recipe_options(args);
  cli::add_activation_options(args);
  app::add_checkpoint_options(args, "50");
  if (!args.parse(argv)) return 0;
  const std::string data = args.get("--data");
  const std::string out = args.get("-o");
  const app::Stage1Recipe recipe = app::read_stage1_recipe(args);
  Stage1TrainOptions opt = recipe.train;
  opt.log_path = args.get("--log");
  opt.checkpoint = app::checkpoint_plan(args, "train-cau", argv, out);
  const int length = recipe.length;

  cli::LoadedActivations networks;
  const FrontEnd front_end = cli::stage1_front_end(args, &networks);
  const Stage1Corpus corpus = load_stage1_corpus(data, args.get("--cache"), front_end);
  std::vector<const ExpertDance*> dances;
  for (const DanceWithMusic& d : corpus.with_music) dances.push_back(&d.dance);
  const std::vector<bool> held_out = hold_out_last_of_each_type(dances);
  std::vector<TrainingSequence> train, val;
  std::string val_names;
  for (size_t i = 0; i < corpus.with_music.size(); ++i) {
    const DanceWithMusic& d = corpus.with_music[i];
    auto seqs = make_sequences(d.dance, d.song.music, corpus.vocab, length,
                               args.has("--snap-beats") ? &d.song.beats : nullptr);
    if (held_out[i]) val_names += " " + d.dance.name;
    (held_out[i] ? val : train).insert((held_out[i] ? val : train).end(), seqs.begin(), seqs.end());
  }
  std::cerr << "train-cau: " << corpus.with_music.size() << " dances with music, " << train.size() << " training / "
            << val.size() << " validation sequences (held out:" << val_names << ")\n";

  nn::CAUPredictorOptions mo = recipe.model;
  mo.vocab = corpus.vocab.size();
  Generator gen(opt.seed);
  nn::CAUPredictor model(mo, gen);
  Stage1Report rep = train_stage1(model, train, val, opt);
  save_stage1_model(out, model, corpus.vocab, corpus.unit_beats,
                    {{"features", front_end.name},
                     {"seed", std::to_string(opt.seed)},
                     {"epochs", std::to_string(opt.epochs)},
                     {"best_epoch", std::to_string(rep.best_epoch)},
                     {"batch", std::to_string(opt.batch)},
                     {"length", std::to_string(length)},
                     {"lr", std::to_string(opt.lr)},
                     {"weight_decay", std::to_string(opt.weight_decay)},
                     {"patience", std::to_string(opt.patience)},
                     {"augment", std::string(opt.transpose ? "transpose " : "") + "stretch " + std::to_string(opt.stretch) +
                                     " jitter " + std::to_string(opt.jitter_s)},
                     {"snap_beats", args.has("--snap-beats") ? "1" : "0"},
                     {"steps", std::to_string(rep.steps)},
                     {"train_nll", std::to_string(rep.train_nll)},
                     {"val_nll", std::to_string(rep.val_nll)},
                     {"val_top1", std::to_string(rep.val_accuracy)},
                     {"val_top5", std::to_string(rep.val_top5)}});
  app::remove_checkpoint(opt.checkpoint);
  std::cout << "wrote " << out << ": train nll " << rep.train_nll << ", validation nll " << rep.val_nll << ", top-1 "
            << rep.val_accuracy << ", top-5 " << rep.val_top5 << "\n";
  return 0;
}

}  // namespace

CHOREO_COMMAND("train-cau", "train the stage-1 CAU predictor on the expert dances", run_train_cau);
