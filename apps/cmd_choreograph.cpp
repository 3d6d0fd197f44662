// `choreo choreograph SONG -o DIR`: stage 1 alone — the CAU sequence for a song, for any dance
// type (waltz included: choosing moves needs no motion), written as DIR/timeline.json.
#include <filesystem>
#include <iostream>

#include "apps/activation_args.h"
#include "apps/assets.h"
#include "apps/cli.h"
#include "apps/output_set.h"
#include "apps/timeline.h"
#include "apps/method/song_features.h"
#include "apps/method/stage1.h"
#include "apps/method/stage1_weights.h"
#include "core/io.h"

namespace fs = std::filesystem;
using namespace choreo;
using namespace choreo::app;
using namespace choreo::method;

namespace {

int run_choreograph(const std::vector<std::string>& argv) {
  cli::Args args("choreograph",
                 "Stage 1 alone: choose the CAU sequence for SONG and write DIR/timeline.json (each unit's tag,\n"
                 "beats and start/end times on the song's beats). Every dance type works, waltz included.");
  args.positional("SONG", "the music (MP3, WAV, FLAC, OGG, Opus, ...)")
      .option("-o", "DIR", "output folder (created if needed)", "out")
      .option("--model", "FILE", "stage-1 CAU predictor weights", "<assets>/models/cau.safetensors")
      .threads("2");
  add_generation_options(args);
  cli::add_activation_options(args);
  if (!args.parse(argv)) return 0;
  const std::string song = args.positionals()[0];
  const std::string out = args.get("-o");
  std::vector<std::string> include, exclude;
  const GenerateOptions gopt = read_generation_options(args, &include, &exclude);
  if (!fs::exists(song)) throw std::runtime_error(song + ": no such file");
  if (fs::exists(out) && !fs::is_directory(out)) throw std::runtime_error(out + ": exists and is not a folder");

  const std::string model_path = resolve_asset(args.get("--model"));
  Stage1Model pred = load_stage1_model(model_path);
  cli::LoadedActivations networks;
  const FrontEnd front_end = cli::stage1_front_end(args, &networks);
  cli::require_model_features(model_path, pred.metadata, front_end);
  std::vector<bool> every_cau(static_cast<size_t>(pred.vocab.size()));
  for (int t = 0; t < pred.vocab.size(); ++t) every_cau[static_cast<size_t>(t)] = pred.vocab.is_cau(t);
  const std::vector<bool> allowed = restrict_units(pred.vocab, every_cau, include, exclude);

  const SongInput in = analyse_song_to_dance(song, "choreograph", gopt.style, front_end);
  const auto units = generate_units(*pred.model, pred.vocab, in.music, in.beats, allowed, pred.unit_beats, gopt);
  if (units.empty()) throw std::runtime_error(song + ": no unit fits the " + std::to_string(in.beats.size()) + " beats found");
  const std::string style = units[0].tag.substr(0, 1);
  OutputSet files(out, {"timeline.json"});
  write_file_atomic(files.staged("timeline.json"), timeline_json(song, in, style, gopt, units).dump(1) + "\n");
  files.commit();
  const std::string path = files.final_path("timeline.json");
  std::cout << "wrote " << path << " (" << units.size() << " units, style " << style << ", " << in.tempo << " bpm)\n";
  return 0;
}

}  // namespace

CHOREO_COMMAND("choreograph", "stage 1 alone: the CAU timeline for a song (any dance type)", run_choreograph);
