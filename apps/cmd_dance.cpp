// `choreo dance SONG -o DIR`: the main job. Music → features and beats → the CAU sequence
// (stage 1) → clips warped onto the beats and stitched, transitions inpainted (stage 2) → the CAU
// timeline (JSON), a BVH and a page that plays the dance with the music.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <iomanip>
#include <sstream>

#include <nlohmann/json.hpp>

#include "apps/activation_args.h"
#include "apps/assets.h"
#include "apps/cli.h"
#include "apps/dance_page.h"
#include "apps/output_set.h"
#include "apps/timeline.h"
#include "apps/method/perform.h"
#include "apps/method/song_features.h"
#include "apps/method/stage1.h"
#include "apps/method/stage1_weights.h"
#include "apps/method/stage2_weights.h"
#include "core/io.h"
#include "motion/bvh.h"
#include "motion/motion_pack.h"

namespace fs = std::filesystem;
using namespace choreo;
using namespace choreo::app;
using namespace choreo::method;

namespace {

int run_dance(const std::vector<std::string>& argv) {
  cli::Args args("dance",
                 "Choreograph SONG: writes DIR/timeline.json (the CAU sequence on the music's beats),\n"
                 "DIR/dance.bvh (80 fps, opens in Blender), DIR/index.html (plays the dance with the music,\n"
                 "which is copied beside it) and DIR/beats.txt.");
  args.positional("SONG", "the music (MP3, WAV, FLAC, OGG, Opus, ...)")
      .option("-o", "DIR", "output folder (created if needed)", "out")
      .option("--model", "FILE", "stage-1 CAU predictor weights", "<assets>/models/cau.safetensors")
      .option("--pack", "DIR", "motion pack", "<assets>/pack")
      .option("--transition", "KIND",
              "linear (blending; the default: the shipped build has no inpainting weights that beat it) or\n"
              "      inpaint (the stage-2 nets from choreo train-inpaint, see --inpaint)",
              "linear")
      .option("--inpaint", "PREFIX", "stage-2 weights PREFIX_joint/_root.safetensors (from choreo train-inpaint)",
              "<assets>/models/inpaint")
      .option("--feet", "KIND", "plant (hold each foot still where a transition puts it on the floor, by two-bone\n"
              "      IK: motion/foot_plant.h) or free (the transitions as blended or inpainted)", "plant")
      .threads("2");
  add_generation_options(args);
  cli::add_activation_options(args);
  if (!args.parse(argv)) return 0;
  const std::string song = args.positionals()[0];
  const std::string out = args.get("-o");
  const std::string model_path = resolve_asset(args.get("--model"));
  const std::string pack_dir = resolve_asset(args.get("--pack"));
  const std::string inpaint_prefix = resolve_asset(args.get("--inpaint"));
  const std::string transition = args.get("--transition");
  if (transition != "inpaint" && transition != "linear") throw cli::UsageError("--transition must be inpaint or linear");
  const std::string feet = args.get("--feet");
  if (feet != "plant" && feet != "free") throw cli::UsageError("--feet must be plant or free");
  std::vector<std::string> include, exclude;
  const GenerateOptions gopt = read_generation_options(args, &include, &exclude);
  if (!fs::exists(song)) throw std::runtime_error(song + ": no such file");
  if (fs::exists(out) && !fs::is_directory(out)) throw std::runtime_error(out + ": exists and is not a folder");

  // Everything is computed and staged before anything reaches DIR (OutputSet): an error leaves
  // DIR as it was.
  std::cerr << "dance: loading " << model_path << ", " << pack_dir << "\n";
  Stage1Model pred = load_stage1_model(model_path);
  cli::LoadedActivations networks;
  const FrontEnd front_end = cli::stage1_front_end(args, &networks);
  cli::require_model_features(model_path, pred.metadata, front_end);
  motion::MotionPack pack = motion::MotionPack::load(pack_dir);
  InpaintModels inpaint;
  if (transition == "inpaint") inpaint = load_inpaint_models(inpaint_prefix);

  const SongInput in = analyse_song_to_dance(song, "dance", gopt.style, front_end);
  std::cerr << "dance: " << in.duration << " s, " << in.beats.size() << " beats, tempo " << in.tempo << " bpm\n";

  const std::vector<bool> allowed = restrict_units(pred.vocab, units_with_motion(pred.vocab, pack), include, exclude);
  std::vector<GeneratedUnit> units = generate_units(*pred.model, pred.vocab, in.music, in.beats, allowed, pred.unit_beats, gopt);
  if (units.empty()) throw std::runtime_error(song + ": no dance unit fits the " + std::to_string(in.beats.size()) + " beats found");
  std::cerr << "dance: " << units.size() << " units, style " << units[0].tag.substr(0, 1) << "\n";

  const motion::FootPlantOptions plant;
  const motion::StitchedDance dance = perform_units(units, in.beats, pack, transition == "inpaint" ? &inpaint : nullptr,
                                                    feet == "plant" ? &plant : nullptr);

  // Timeline.
  nlohmann::json tl = timeline_json(song, in, units[0].tag.substr(0, 1), gopt, units);
  tl["transition"] = transition;
  tl["feet"] = feet;
  tl["fps"] = dance.motion.fps;
  PageData page;
  page.title = fs::path(song).stem().string();
  for (size_t i = 0; i < units.size(); ++i) {
    const GeneratedUnit& u = units[i];
    const double t0 = in.beats[static_cast<size_t>(u.first_beat)], t1 = in.beats[static_cast<size_t>(u.first_beat + u.beats)];
    tl["units"][i]["first_frame"] = dance.clips[i].first_frame;
    tl["units"][i]["frames"] = dance.clips[i].frames;
    page.timeline.push_back({u.tag, t0, t1, u.beats});
  }
  page.beats = in.beats;
  page.motion = page_motion(dance.motion);
  const std::string music_name = "music" + fs::path(song).extension().string();
  page.audio_file = music_name;

  OutputSet files(out, {"timeline.json", "dance.bvh", "beats.txt", music_name, "index.html"});
  write_file_atomic(files.staged("timeline.json"), tl.dump(1) + "\n");
  motion::write_bvh(files.staged("dance.bvh"), dance.motion);
  std::ostringstream bt;
  for (double b : in.beats) bt << std::fixed << std::setprecision(3) << b << "\n";
  write_file_atomic(files.staged("beats.txt"), bt.str());
  write_file_atomic(files.staged(music_name), read_file(song));
  write_dance_page(files.staged("index.html"), page);
  files.commit();
  auto at = [&](const std::string& name) { return files.final_path(name); };
  std::cout << "wrote " << at("timeline.json") << " (" << units.size() << " units), " << at("dance.bvh") << " ("
            << dance.motion.frames() << " frames at " << dance.motion.fps << " fps), " << at("index.html") << "\n";
  return 0;
}

}  // namespace

CHOREO_COMMAND("dance", "choreograph a song: CAU timeline, BVH and a page that plays it", run_dance);
