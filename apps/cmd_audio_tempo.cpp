// `choreo eval-tempo`: tracked tempo vs the annotated beat grid on every song of the ChoreoNet
// dataset that has music (see audio/tempo_eval.h for the rule); prints a Markdown table and the
// pass rate, double and half errors counted separately.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <sstream>

#include "apps/cli.h"
#include "audio/decode.h"
#include "audio/features.h"
#include "audio/parallel.h"
#include "audio/tempo_eval.h"
#include "core/io.h"

namespace {
namespace fs = std::filesystem;
using namespace choreo::audio;

int run_eval_tempo(const std::vector<std::string>& argv) {
  choreo::cli::Args args("eval-tempo",
                         "Track every song of the ChoreoNet dataset and compare its tempo with the annotated grid\n"
                         "(sum of CAU beats over start_pos..end_pos at 25 fps); a match is within --tolerance.");
  args.option("--data", "DIR", "the dataset folder (with choreography/ and music/)", "../shared/data/choreonet")
      .option("--jobs", "N", "songs processed at once (default: hardware threads)")
      .option("--tolerance", "FRACTION", "relative tempo tolerance", "0.04")
      .option("-o", "FILE", "also write the Markdown table to FILE");
  if (!args.parse(argv)) return 0;
  const std::string dir = args.get("--data");
  const double tol = args.get_double("--tolerance", 0.001, 0.5);
  std::vector<GridDance> songs;
  for (const GridDance& d : read_grid_dances(dir))
    if (fs::exists(d.music_path(dir))) songs.push_back(d);
  if (songs.empty()) throw std::runtime_error(dir + ": no music files found under music/");
  const int jobs = args.has("--jobs") ? args.get_int("--jobs", 1, 256) : default_jobs(songs.size());
  struct Row {
    double tracked = 0, duration = 0, seconds = 0;
    TempoVerdict verdict = TempoVerdict::no_beats;
    std::string note;
  };
  std::vector<Row> rows(songs.size());
  std::mutex mu;
  size_t done = 0;
  parallel_for_each(songs.size(), jobs, [&](size_t i) {
    const auto t0 = std::chrono::steady_clock::now();
    Row& r = rows[i];
    try {
      DecodedInfo info;
      DecodeOptions dopt;
      dopt.allow_truncated = true;
      const Audio a = load_audio(songs[i].music_path(dir), &info, dopt);
      if (info.truncated) r.note = "file truncated";
      const SongFeatures f = extract_features(a.samples);
      r.duration = a.duration();
      r.tracked = tempo_in_span(f.beats, songs[i].start_s, songs[i].end_s);
      r.verdict = classify_tempo(r.tracked, songs[i].bpm(), tol);
      if (r.verdict == TempoVerdict::no_beats && songs[i].end_s > r.duration) r.note = "grid beyond the audio";
    } catch (const std::exception& e) {
      r.note = e.what();
    }
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::lock_guard<std::mutex> lock(mu);
    std::fprintf(stderr, "[%zu/%zu] %s/%d\n", ++done, songs.size(), songs[i].style.c_str(), songs[i].id);
  });
  std::ostringstream md;
  md << "| song | span (s) | grid bpm | tracked bpm | ratio | verdict | note |\n|---|---|---|---|---|---|---|\n";
  int count[5] = {0, 0, 0, 0, 0};
  double audio = 0, secs = 0;
  char buf[512];
  for (size_t i = 0; i < songs.size(); ++i) {
    const GridDance& d = songs[i];
    const Row& r = rows[i];
    count[int(r.verdict)]++;
    audio += r.duration;
    secs += r.seconds;
    std::snprintf(buf, sizeof buf, "| %s/%d | %.1f-%.1f | %.1f | %.1f | %.3f | %s | %s |\n", d.style.c_str(), d.id, d.start_s, d.end_s,
                  d.bpm(), r.tracked, d.bpm() > 0 ? r.tracked / d.bpm() : 0.0, verdict_name(r.verdict), r.note.c_str());
    md << buf;
  }
  const int n = int(songs.size());
  std::snprintf(buf, sizeof buf,
                "\nmatch within %.0f %%: %d of %d (%.1f %%); double tempo: %d; half tempo: %d; other: %d; no beats: %d\n"
                "time: %.1f min of audio, %.2f s of processing per minute of audio (wall, %d jobs, incl. decoding)\n",
                tol * 100, count[0], n, 100.0 * count[0] / n, count[1], count[2], count[3], count[4], audio / 60,
                secs / (audio / 60), jobs);
  md << buf;
  std::fputs(md.str().c_str(), stdout);
  if (args.has("-o")) choreo::write_file_atomic(args.get("-o"), md.str());
  return count[0] * 10 >= n * 9 ? 0 : 3;  // 3: below the 90 % target
}
}  // namespace

CHOREO_COMMAND("eval-tempo", "tempo of every dataset song vs its annotated beat grid", run_eval_tempo);
