// `choreo beats SONG`: beat times, one per line in seconds (like madmom's `DBNBeatTracker single`).
#include <cstdio>
#include <iostream>

#include "apps/activation_args.h"
#include "apps/cli.h"
#include "audio/decode.h"
#include "audio/features.h"
#include "audio/style_tempo.h"
#include "audio/times_io.h"
#include "core/io.h"

namespace {
using namespace choreo::audio;

int run_beats(const std::vector<std::string>& argv) {
  choreo::cli::Args args("beats", "Track the beats of SONG and print their times (s), one per line.");
  args.positional("SONG", "audio file")
      .option("-o", "FILE", "write the beats to FILE (atomically) instead of stdout")
      .option("--min-bpm", "BPM", "slowest tempo tracked", "55")
      .option("--max-bpm", "BPM", "fastest tempo tracked", "215")
      .option("--style", "S", "track in the tempo range of this dance: C, R, T, W, or auto for any of them\n"
                              "(instead of --min/--max-bpm)")
      .flag("--tempo", "print the tempo (bpm) on stderr too")
      .flag("--strict", "treat a truncated file as an error");
  choreo::cli::add_activation_options(args);
  if (!args.parse(argv)) return 0;
  FeatureOptions opt;
  const auto activation = choreo::cli::apply_activation_options(args, opt);
  opt.dbn.min_bpm = args.get_double("--min-bpm", 20, 400);
  opt.dbn.max_bpm = args.get_double("--max-bpm", 20, 400);
  if (args.has("--style")) {
    if (args.has("--min-bpm") || args.has("--max-bpm"))
      throw choreo::cli::UsageError("--style sets the tempo range: give it or --min-bpm/--max-bpm, not both");
    try {
      use_style_tempo(opt.dbn, args.get("--style"));
    } catch (const std::invalid_argument& e) {
      throw choreo::cli::UsageError(std::string("--style: ") + e.what());
    }
  }
  if (opt.dbn.max_bpm <= opt.dbn.min_bpm * 1.05) throw choreo::cli::UsageError("--max-bpm must exceed --min-bpm");
  if (60.0 * kFeatureFps / opt.dbn.min_bpm - 60.0 * kFeatureFps / opt.dbn.max_bpm > 250)
    throw choreo::cli::UsageError("tempo range too wide (at most 250 beat periods of 10 ms)");
  const std::string song = args.positionals()[0];
  DecodedInfo info;
  DecodeOptions dopt;
  dopt.allow_truncated = !args.has("--strict");
  const Audio a = load_audio(song, &info, dopt);
  if (info.truncated) std::cerr << "warning: " << song << ": truncated; tracking the decoded " << a.duration() << " s\n";
  const SongFeatures f = extract_features(a.samples, opt);
  if (args.has("-o"))
    write_times(args.get("-o"), f.beats);
  else
    std::cout << format_times(f.beats);
  if (args.has("--tempo")) std::fprintf(stderr, "tempo %.2f bpm\n", f.tempo);
  return 0;
}
}  // namespace

CHOREO_COMMAND("beats", "print the beat times of a song", run_beats);
