// The song feature cache: an entry is used only for its own song, and a damaged entry (wrong shape,
// non-finite values, beats out of order, a malformed number) is refused naming the file, so
// analyse_song recomputes the song instead of handing stage 1 a matrix it would misread.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <functional>
#include <limits>

#include "apps/method/song_cache.h"
#include "apps/method/song_features.h"
#include "tests/audio/synth.h"
#include "tests/support/shared_data.h"

using namespace choreo;
using namespace choreo::method;
namespace fs = std::filesystem;

namespace {
SongInput small_song(int frames) {
  SongInput s;
  s.music.frames = frames;
  s.music.channels = 14;
  for (int i = 0; i < frames * 14; ++i) s.music.x.push_back(0.001f * static_cast<float>(i));
  s.beats = {0.5, 1.0, 1.5};
  s.tempo = 120;
  s.duration = frames / 100.0;
  return s;
}
// A 6-s synthetic click track as DIR/click.wav; returns its path.
std::string write_click_song(const std::string& dir) {
  test::SynthSpec spec;
  spec.seconds = 6;
  const test::Synth synth = test::synthesize(spec);
  const std::string song = dir + "/click.wav";
  test::write_audio(song, synth.x, spec.sample_rate, 1, SF_FORMAT_WAV | SF_FORMAT_PCM_16);
  return song;
}
}  // namespace

TEST_CASE("song cache: an entry serves its own key only and round-trips", "[method][cache]") {
  const std::string dir = test::make_temp_dir("songcache");
  const std::string file = dir + "/entry.safetensors";
  write_song_cache(file, "song|1|2", small_song(5));
  const SafetensorsFile f = load_safetensors(file);
  CHECK_FALSE(song_from_cache(f, "other|1|2").has_value());
  const std::optional<SongInput> s = song_from_cache(f, "song|1|2");
  REQUIRE(s.has_value());
  CHECK(s->music.frames == 5);
  CHECK(s->music.channels == 14);
  CHECK(s->music.x == small_song(5).music.x);
  CHECK(s->beats == std::vector<double>{0.5, 1.0, 1.5});
  CHECK(s->tempo == 120);
  fs::remove_all(dir);
}

TEST_CASE("song cache: damaged entries are refused naming the file", "[method][cache]") {
  const std::string dir = test::make_temp_dir("songcache_bad");
  const std::string file = dir + "/entry.safetensors";
  write_song_cache(file, "k", small_song(4));
  const SafetensorsFile good = load_safetensors(file);
  using Edit = std::function<void(SafetensorsFile&)>;
  auto set_tensor = [](SafetensorsFile& f, const std::string& name, Tensor t) {
    for (auto& [n, x] : f.tensors)
      if (n == name) x = t;
  };
  const std::vector<std::pair<const char*, Edit>> cases = {
      {"1-D features", [&](SafetensorsFile& f) { set_tensor(f, "features", Tensor::zeros({56})); }},
      {"3 channels", [&](SafetensorsFile& f) { set_tensor(f, "features", Tensor::zeros({4, 3})); }},
      {"no frames", [&](SafetensorsFile& f) { set_tensor(f, "features", Tensor::zeros({0, 14})); }},
      {"NaN feature", [&](SafetensorsFile& f) { set_tensor(f, "features", Tensor::full({4, 14}, std::numeric_limits<real>::quiet_NaN())); }},
      {"2-D beats", [&](SafetensorsFile& f) { set_tensor(f, "beats", Tensor::zeros({2, 2})); }},
      {"beats backwards", [&](SafetensorsFile& f) { set_tensor(f, "beats", Tensor::from({2}, {1.0, 0.5})); }},
      {"no beats tensor", [](SafetensorsFile& f) { f.tensors.pop_back(); }},
      {"tempo not a number", [](SafetensorsFile& f) { f.metadata["tempo"] = "120bpm"; }},
      {"duration missing", [](SafetensorsFile& f) { f.metadata.erase("duration"); }},
  };
  for (const auto& [what, edit] : cases) {
    SafetensorsFile f = load_safetensors(file);
    edit(f);
    INFO(what);
    CHECK_THROWS_WITH(song_from_cache(f, "k"), Catch::StartsWith(file + ": feature cache"));
  }
  CHECK_NOTHROW(song_from_cache(good, "k"));
  fs::remove_all(dir);
}

TEST_CASE("song cache: analyse_song recomputes a damaged entry instead of using it", "[method][cache]") {
  const std::string dir = test::make_temp_dir("songcache_song");
  const std::string song = write_click_song(dir), cache = dir + "/cache";
  const SongInput fresh = analyse_song(song, cache);
  REQUIRE(fresh.music.channels == 14);
  // Overwrite the entry analyse_song wrote with a 3-channel matrix under the song's own key.
  const std::string key = song_cache_key(song);
  const std::string file = cache + "/" + std::to_string(std::hash<std::string>{}(key)) + ".safetensors";
  REQUIRE(fs::exists(file));
  SongInput bad = small_song(2);
  bad.music.channels = 3;
  bad.music.x.resize(6);
  write_song_cache(file, key, bad);
  const SongInput again = analyse_song(song, cache);
  CHECK(again.music.channels == 14);
  CHECK(again.music.frames == fresh.music.frames);
  CHECK(again.music.x == fresh.music.x);
  fs::remove_all(dir);
}

TEST_CASE("song cache: an entry written by a front-end of another version is recomputed", "[method][cache]") {
  const std::string dir = test::make_temp_dir("songcache_version");
  const std::string song = write_click_song(dir), cache = dir + "/cache";
  const SongInput fresh = analyse_song(song, cache);
  const std::string key = song_cache_key(song);
  const std::string version = "|features v" + std::to_string(audio::kFeaturePipelineVersion);
  REQUIRE(key.size() > version.size());
  REQUIRE(key.substr(key.size() - version.size()) == version);
  // The same song's entry as an older front-end would have keyed it, with other beats in it.
  const std::string older = key.substr(0, key.size() - version.size()) + "|features v" +
                            std::to_string(audio::kFeaturePipelineVersion - 1);
  const std::string file = cache + "/" + std::to_string(std::hash<std::string>{}(key)) + ".safetensors";
  SongInput stale = fresh;
  stale.beats = {0.5, 1.5};
  write_song_cache(file, older, stale);
  const SongInput again = analyse_song(song, cache);
  CHECK(again.beats == fresh.beats);
  CHECK(again.music.x == fresh.music.x);
  fs::remove_all(dir);
}
