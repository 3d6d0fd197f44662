// `choreo features SONG... -o DIR`: the audio front-end over many songs, in parallel. Each song gets
// DIR/<name>/ (see audio/feature_files.h) written atomically; progress goes to stderr; one failing
// song is reported on one line and does not stop the others (exit status 1 at the end).
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <map>
#include <set>

#include "apps/activation_args.h"
#include "apps/cli.h"
#include "audio/decode.h"
#include "audio/feature_files.h"
#include "audio/features.h"
#include "audio/style_tempo.h"
#include "audio/parallel.h"

namespace {
namespace fs = std::filesystem;
using namespace choreo::audio;

// Output names: the file stem, prefixed with parent folders ("C_1") only where stems collide.
std::vector<std::string> output_names(const std::vector<std::string>& songs) {
  std::vector<std::string> names(songs.size());
  for (int depth = 0; depth < 8; ++depth) {
    std::map<std::string, int> count;
    for (size_t i = 0; i < songs.size(); ++i) {
      fs::path p = fs::absolute(songs[i]).lexically_normal();
      std::string n = p.stem().string();
      fs::path parent = p.parent_path();
      for (int d = 0; d < depth && !parent.empty() && parent != parent.root_path(); ++d) {
        n = parent.filename().string() + "_" + n;
        parent = parent.parent_path();
      }
      names[i] = n;
      count[n]++;
    }
    bool unique = true;
    for (const auto& [n, c] : count) unique = unique && c == 1;
    if (unique) return names;
  }
  throw choreo::cli::UsageError("the same song is given twice (names collide even with their folders)");
}

int run_features(const std::vector<std::string>& argv) {
  choreo::cli::Args args("features",
                         "Extract ChoreoNet's audio features (chroma, beat and onset activations at 100 fps), beats,\n"
                         "onsets and tempo from each SONG into DIR/<name>/. Songs run in parallel; results do not\n"
                         "depend on --jobs.");
  args.positional("SONG", "audio file (WAV, FLAC, OGG, Opus, MP3, ...)", true)
      .option("-o", "DIR", "output folder (created if needed)")
      .option("--jobs", "N", "songs processed at once (default: hardware threads)")
      .flag("--strict", "treat a truncated file as an error (default: warn and analyse the decodable part)")
      .option("--style", "S", "track the beats in the tempo range of this dance: C, R, T, W, or auto for any of them")
      .flag("--quiet", "no progress on stderr");
  choreo::cli::add_activation_options(args);
  if (!args.parse(argv)) return 0;
  FeatureOptions fopt;
  const auto activation = choreo::cli::apply_activation_options(args, fopt);
  if (args.has("--style")) {
    try {
      use_style_tempo(fopt.dbn, args.get("--style"));
    } catch (const std::invalid_argument& e) {
      throw choreo::cli::UsageError(std::string("--style: ") + e.what());
    }
  }
  if (!args.has("-o")) throw choreo::cli::UsageError("missing -o DIR");
  const std::string out = args.get("-o");
  const auto& songs = args.positionals();
  const int jobs = args.has("--jobs") ? args.get_int("--jobs", 1, 256) : default_jobs(songs.size());
  const bool strict = args.has("--strict"), quiet = args.has("--quiet");
  const std::vector<std::string> names = output_names(songs);
  std::error_code ec;
  if (fs::exists(out, ec) && !fs::is_directory(out, ec)) throw std::runtime_error(out + ": exists and is not a folder");

  std::mutex mu;
  size_t done = 0, failed = 0;
  double audio_s = 0;
  const auto t0 = std::chrono::steady_clock::now();
  parallel_for_each(songs.size(), jobs, [&](size_t i) {
    const auto s0 = std::chrono::steady_clock::now();
    std::string line;
    bool ok = true;
    double dur = 0;
    try {
      DecodedInfo info;
      DecodeOptions dopt;
      dopt.allow_truncated = !strict;
      const Audio a = load_audio(songs[i], &info, dopt);
      const SongFeatures f = extract_features(a.samples, fopt);
      write_song_outputs(out, names[i], f, songs[i], info);
      dur = a.duration();
      const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - s0).count();
      char buf[256];
      std::snprintf(buf, sizeof buf, "%s -> %s/%s: %.1f s of audio in %.2f s, tempo %.1f bpm, %zu beats, %zu onsets",
                    songs[i].c_str(), out.c_str(), names[i].c_str(), dur, secs, f.tempo, f.beats.size(), f.onsets.size());
      line = buf;
      if (info.truncated)
        line = "warning: " + songs[i] + ": truncated (header announces " + std::to_string(info.announced_frames) +
               " frames, decoded " + std::to_string(info.decoded_frames) + "); analysed the decoded part\n" + line;
    } catch (const std::exception& e) {
      ok = false;
      line = std::string("choreo features: error: ") + e.what();
    }
    std::lock_guard<std::mutex> lock(mu);
    ++done;
    audio_s += dur;
    if (!ok) ++failed;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double eta = done ? elapsed / done * (songs.size() - done) : 0;
    if (!ok || !quiet || line.rfind("warning", 0) == 0) {
      std::fprintf(stderr, "[%zu/%zu] %s", done, songs.size(), line.c_str());
      if (ok) std::fprintf(stderr, " (ETA %.0f s)", eta);
      std::fputc('\n', stderr);
    }
  });
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!quiet)
    std::fprintf(stderr, "features: %zu of %zu songs done, %.1f min of audio in %.1f s (%d jobs)%s\n", songs.size() - failed,
                 songs.size(), audio_s / 60, elapsed, jobs, failed ? ", some FAILED" : "");
  return failed ? 1 : 0;
}
}  // namespace

CHOREO_COMMAND("features", "audio features, beats, onsets and tempo of songs (parallel)", run_features);
