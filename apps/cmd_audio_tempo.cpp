// `choreo eval-tempo`: the beat tracker on every song of the ChoreoNet dataset that has music,
// against two references (see audio/tempo_eval.h):
// - the metrical level against the experts' annotated grid: ok (within --tolerance), double,
//   half, other — on the songs that count (the 8 whose grid contradicts the pulse are shown, not
//   counted);
// - the beat phase against madmom's own beats (RNN activation + DBN, the paper's front-end): beat
//   F, CMLt, AMLt, and madmom's level against the grid, so it is visible where the comparison of
//   phase is fair (madmom at the experts' level too).
// Prints a Markdown table and the totals. `--tracking` chooses the tempo range as the commands do:
// `beats` (55–215 bpm, `choreo beats`), `auto` (the four dances' union, `choreo dance`), `dance`
// (each song's own dance, `--style C|R|T|W`).
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <sstream>

#include "apps/cli.h"
#include "audio/beat_eval.h"
#include "audio/decode.h"
#include "audio/features.h"
#include "audio/mp3_gapless.h"
#include "audio/parallel.h"
#include "audio/style_tempo.h"
#include "audio/tempo_eval.h"
#include "audio/times_io.h"
#include "core/io.h"

namespace {
namespace fs = std::filesystem;
using namespace choreo::audio;

const char* level_name(TempoVerdict v) {
  switch (v) {
    case TempoVerdict::match: return "ok";
    case TempoVerdict::double_tempo: return "double";
    case TempoVerdict::half_tempo: return "half";
    case TempoVerdict::other_ratio: return "other";
    case TempoVerdict::no_beats: return "no beats";
  }
  return "?";
}

int run_eval_tempo(const std::vector<std::string>& argv) {
  choreo::cli::Args args("eval-tempo",
                         "Track every song of the ChoreoNet dataset; compare the metrical level with the annotated grid\n"
                         "(sum of CAU beats over start_pos..end_pos at 25 fps) and the beats with madmom's.");
  args.option("--data", "DIR", "the dataset folder (with choreography/ and music/)", "../shared/data/choreonet")
      .option("--madmom", "DIR", "madmom's beats, <style>_<id>.beats (default: DATA/beats_madmom)")
      .option("--jobs", "N", "songs processed at once (default: hardware threads)")
      .option("--tolerance", "FRACTION", "relative tempo tolerance of a level match", "0.04")
      .option("--tracking", "MODE", "tempo range: beats (55-215 bpm, as `choreo beats`), auto (the four dances',\n"
                                    "as `choreo dance`), dance (each song's own, as --style C|R|T|W)", "beats")
      .option("--transition-lambda", "X", "the tracker's tempo-change penalty (default: the pipeline's, " +
                                              std::to_string(int(pipeline_dbn_options().transition_lambda)) + "; madmom's is 100)")
      .option("-o", "FILE", "also write the Markdown table to FILE");
  if (!args.parse(argv)) return 0;
  const std::string dir = args.get("--data");
  const std::string madmom_dir = args.has("--madmom") ? args.get("--madmom") : dir + "/beats_madmom";
  const double tol = args.get_double("--tolerance", 0.001, 0.5);
  const double lambda = args.has("--transition-lambda") ? args.get_double("--transition-lambda", 1, 1e5)
                                                        : pipeline_dbn_options().transition_lambda;
  std::vector<GridDance> songs;
  for (const GridDance& d : read_grid_dances(dir))
    if (fs::exists(d.music_path(dir))) songs.push_back(d);
  if (songs.empty()) throw std::runtime_error(dir + ": no music files found under music/");
  // The reference beats are read before the long work, so a missing or malformed file stops at once.
  std::vector<std::vector<double>> madmom(songs.size());
  // madmom's beats were tracked on a plain (sox) decoding of each MP3: moved onto the gapless
  // timeline choreo decodes (and a browser plays), they compare phase with phase (mp3_gapless.h).
  std::vector<double> lead(songs.size());
  for (size_t i = 0; i < songs.size(); ++i) {
    madmom[i] = read_times(madmom_dir + "/" + songs[i].style + "_" + std::to_string(songs[i].id) + ".beats");
    lead[i] = mp3_plain_decoder_lead(songs[i].music_path(dir));
    std::vector<double> moved;
    for (double t : madmom[i])
      if (t - lead[i] >= 0) moved.push_back(t - lead[i]);
    madmom[i] = moved;
  }
  const int jobs = args.has("--jobs") ? args.get_int("--jobs", 1, 256) : default_jobs(songs.size());
  const std::string tracking = args.get("--tracking");
  if (tracking != "beats" && tracking != "auto" && tracking != "dance")
    throw choreo::cli::UsageError("--tracking must be beats, auto or dance");
  struct Row {
    double tracked = 0, madmom_bpm = 0, duration = 0, seconds = 0;
    TempoVerdict level = TempoVerdict::no_beats, madmom_level = TempoVerdict::no_beats;
    BeatScores vs_madmom;
    std::string note;
  };
  std::vector<Row> rows(songs.size());
  std::mutex mu;
  size_t done = 0;
  parallel_for_each(songs.size(), jobs, [&](size_t i) {
    const auto t0 = std::chrono::steady_clock::now();
    Row& r = rows[i];
    const GridDance& d = songs[i];
    try {
      DecodedInfo info;
      DecodeOptions dopt;
      dopt.allow_truncated = true;
      const Audio a = load_audio(d.music_path(dir), &info, dopt);
      if (info.truncated) r.note = "file truncated";
      FeatureOptions fo;
      fo.dbn.transition_lambda = lambda;
      if (tracking != "beats") use_style_tempo(fo.dbn, tracking == "auto" ? "auto" : d.style);
      const SongFeatures f = extract_features(a.samples, fo);
      r.duration = a.duration();
      r.tracked = tempo_in_span(f.beats, d.start_s, d.end_s);
      r.level = classify_tempo(r.tracked, d.bpm(), tol);
      r.madmom_bpm = tempo_in_span(madmom[i], d.start_s, d.end_s);
      r.madmom_level = classify_tempo(r.madmom_bpm, d.bpm(), tol);
      r.vs_madmom = evaluate_beats(madmom[i], f.beats);
      if (r.level == TempoVerdict::no_beats && d.end_s > r.duration) r.note = "grid beyond the audio";
    } catch (const std::exception& e) {
      r.note = e.what();
    }
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::lock_guard<std::mutex> lock(mu);
    std::fprintf(stderr, "[%zu/%zu] %s/%d\n", ++done, songs.size(), d.style.c_str(), d.id);
  });

  std::ostringstream md;
  md << "| song | grid bpm | choreo bpm | level | madmom bpm | madmom level | madmom shift (ms) | F vs madmom | CMLt | "
        "AMLt | note |\n|---|---|---|---|---|---|---|---|---|---|---|\n";
  int counted = 0, level_ok = 0, madmom_ok = 0, fair = 0;
  int wrong[5] = {0, 0, 0, 0, 0};
  double f_fair = 0, f_fair_min = 1, f_all = 0, f_all_min = 1, audio = 0, secs = 0;
  char buf[768];
  for (size_t i = 0; i < songs.size(); ++i) {
    const GridDance& d = songs[i];
    const Row& r = rows[i];
    const bool counts = !grid_contradicts_pulse(d.style, d.id);
    std::string note = r.note;
    if (!counts) note = note.empty() ? "grid contradicts the pulse: not counted" : note + "; not counted";
    if (counts) {
      counted++;
      level_ok += r.level == TempoVerdict::match;
      wrong[int(r.level)]++;
      madmom_ok += r.madmom_level == TempoVerdict::match;
      if (r.madmom_level == TempoVerdict::match) {
        fair++;
        f_fair += r.vs_madmom.f_measure;
        f_fair_min = std::min(f_fair_min, r.vs_madmom.f_measure);
      }
    }
    f_all += r.vs_madmom.f_measure;
    f_all_min = std::min(f_all_min, r.vs_madmom.f_measure);
    audio += r.duration;
    secs += r.seconds;
    std::snprintf(buf, sizeof buf, "| %s/%d | %.1f | %.1f | %s | %.1f | %s | %.1f | %.3f | %.3f | %.3f | %s |\n",
                  d.style.c_str(), d.id, d.bpm(), r.tracked, counts ? level_name(r.level) : "-", r.madmom_bpm,
                  counts ? level_name(r.madmom_level) : "-", -1000 * lead[i], r.vs_madmom.f_measure, r.vs_madmom.cml_t,
                  r.vs_madmom.aml_t, note.c_str());
    md << buf;
  }
  const int n = int(songs.size());
  std::snprintf(buf, sizeof buf,
                "\nmetrical level (%s): choreo at the experts' level on %d of %d songs that count (double %d, half %d, "
                "other %d, no beats %d); madmom on %d of %d\n"
                "beat F against madmom where madmom is at the experts' level (%d songs): mean %.3f, min %.3f; "
                "over all %d songs: mean %.3f, min %.3f\n"
                "time: %.1f min of audio, %.2f s of processing per minute of audio (wall, %d jobs, incl. decoding)\n",
                tracking == "dance"  ? "each song tracked in its dance's tempo range"
                : tracking == "auto" ? "tracked in the four dances' tempo range"
                                     : "tracked at 55-215 bpm", level_ok, counted,
                wrong[int(TempoVerdict::double_tempo)], wrong[int(TempoVerdict::half_tempo)],
                wrong[int(TempoVerdict::other_ratio)], wrong[int(TempoVerdict::no_beats)], madmom_ok, counted, fair,
                fair ? f_fair / fair : 0.0, fair ? f_fair_min : 0.0, n, f_all / n, f_all_min, audio / 60,
                secs / (audio / 60), jobs);
  md << buf;
  std::fputs(md.str().c_str(), stdout);
  if (args.has("-o")) choreo::write_file_atomic(args.get("-o"), md.str());
  return 0;
}
}  // namespace

CHOREO_COMMAND("eval-tempo", "beat tracking on every dataset song: level vs the experts' grid, beats vs madmom's",
               run_eval_tempo);
