// `choreo train-cau`: trains the stage-1 CAU predictor on the expert choreographies and their music.
#include <filesystem>
#include <iostream>
#include <map>
#include <set>

#include "apps/choreography.h"
#include "apps/cli.h"
#include "apps/song_features.h"
#include "apps/stage1.h"
#include "core/safetensors.h"
#ifdef _OPENMP
#include <omp.h>
#endif

namespace fs = std::filesystem;
using namespace choreo;
using namespace choreo::app;

namespace {

int run_train_cau(const std::vector<std::string>& argv) {
  cli::Args args("train-cau",
                 "Train the stage-1 CAU predictor (teacher forcing, RMSprop) on the ChoreoNet expert dances.\n"
                 "One dance of each type with music is held out for validation.");
  args.option("--data", "DIR", "the ChoreoNet data folder (choreography/, music/, movement_interval.csv)",
              "../shared/data/choreonet")
      .option("-o", "FILE", "where to write the weights (safetensors)", "cau.safetensors")
      .option("--epochs", "N", "training epochs", "40")
      .option("--batch", "N", "sequences per step", "8")
      .option("--length", "N", "CAU steps per training sequence", "32")
      .option("--lr", "X", "RMSprop learning rate", "0.001")
      .option("--seed", "S", "seed of initialisation and batch order", "0")
      .option("--threads", "N", "OpenMP threads (results are identical at any count)", "2")
      .option("--cache", "DIR", "feature cache folder", "build/feature-cache");
  if (!args.parse(argv)) return 0;
  const std::string data = args.get("--data");
  const std::string out = args.get("-o");
  Stage1TrainOptions opt;
  opt.epochs = args.get_int("--epochs", 1, 100000);
  opt.batch = args.get_int("--batch", 1, 1024);
  opt.lr = args.get_double("--lr", 1e-7, 10);
  opt.seed = static_cast<std::uint64_t>(args.get_int("--seed", 0, 2147483647));
  const int length = args.get_int("--length", 2, 1000);
#ifdef _OPENMP
  omp_set_num_threads(args.get_int("--threads", 1, 256));
#endif
  if (!fs::is_directory(data)) throw std::runtime_error(data + ": no such data folder");

  std::map<std::string, int> cau_beats;
  const Vocabulary vocab = Vocabulary::from_tags(load_cau_tags(data, &cau_beats));
  std::vector<ExpertDance> dances = load_expert_dances(data);
  // Analyse every song that exists; hold out the last dance (by id) of each type with music.
  std::vector<std::pair<const ExpertDance*, SongInput>> songs;
  for (const ExpertDance& d : dances) {
    const std::string path = data + "/music/" + d.type + "/" + std::to_string(d.id) + ".mp3";
    if (!fs::exists(path)) continue;
    std::cerr << "train-cau: analysing " << path << "\n";
    try {
      songs.push_back({&d, analyse_song(path, args.get("--cache"))});
    } catch (const std::exception& e) {
      // The dataset has damaged files (e.g. a truncated MP3): leave that dance out, say so.
      std::cerr << "train-cau: warning: skipping " << d.name << ": " << e.what() << "\n";
    }
  }
  if (songs.empty()) throw std::runtime_error(data + "/music: no song of any dance found");
  std::map<std::string, int> last_id;
  for (auto& [d, s] : songs) last_id[d->type] = std::max(last_id[d->type], d->id);
  std::vector<TrainingSequence> train, val;
  std::set<std::string> val_names;
  for (auto& [d, s] : songs) {
    auto seqs = make_sequences(*d, s.music, vocab, length);
    const bool held_out = d->id == last_id[d->type];
    if (held_out) val_names.insert(d->name);
    (held_out ? val : train).insert((held_out ? val : train).end(), seqs.begin(), seqs.end());
  }
  std::cerr << "train-cau: " << songs.size() << " dances with music, " << train.size() << " training / " << val.size()
            << " validation sequences (held out:";
  for (const auto& n : val_names) std::cerr << ' ' << n;
  std::cerr << ")\n";

  nn::CAUPredictorOptions mo;
  mo.vocab = vocab.size();
  Generator gen(opt.seed);
  nn::CAUPredictor model(mo, gen);
  Stage1Report rep = train_stage1(model, train, val, opt);

  std::string tags;
  for (const std::string& t : vocab.tags) tags += (tags.empty() ? "" : ",") + t;
  std::string beats;
  for (const std::string& t : vocab.tags) beats += (beats.empty() ? "" : ",") + std::to_string(cau_beats.count(t) ? cau_beats[t] : 0);
  model.save(out, {{"model", "CAUPredictor"},
                   {"options", mo.to_json()},
                   {"vocabulary", tags},
                   {"unit_beats", beats},
                   {"seed", std::to_string(opt.seed)},
                   {"epochs", std::to_string(opt.epochs)},
                   {"steps", std::to_string(rep.steps)},
                   {"train_nll", std::to_string(rep.train_nll)},
                   {"val_nll", std::to_string(rep.val_nll)},
                   {"val_top1", std::to_string(rep.val_accuracy)},
                   {"val_top5", std::to_string(rep.val_top5)}});
  std::cout << "wrote " << out << ": train nll " << rep.train_nll << ", validation nll " << rep.val_nll << ", top-1 "
            << rep.val_accuracy << ", top-5 " << rep.val_top5 << "\n";
  return 0;
}

}  // namespace

CHOREO_COMMAND("train-cau", "train the stage-1 CAU predictor on the expert dances", run_train_cau);
