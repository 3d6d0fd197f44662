// End-to-end: the `choreo features / beats / eval-beats / eval-onsets` commands as a user runs them,
// including bad input (one-line error naming the file, non-zero exit, no partial output) and
// parallel runs giving byte-identical results.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include "audio/times_io.h"
#include "core/io.h"
#include "tests/audio/synth.h"
#include "tests/support/shared_data.h"

namespace fs = std::filesystem;
using choreo::test::choreo_binary;
using choreo::test::run_command;

namespace {
std::string make_song(const std::string& dir, const std::string& name, double bpm, int rate = 44100, int channels = 1) {
  choreo::test::SynthSpec s;
  s.bpm = bpm;
  s.seconds = 8;
  s.sample_rate = rate;
  s.pad = {60, 64, 67};
  const auto x = choreo::test::synthesize(s);
  std::vector<float> inter;
  for (float v : x.x)
    for (int c = 0; c < channels; ++c) inter.push_back(v);
  const std::string p = dir + "/" + name;
  choreo::test::write_audio(p, inter, rate, channels, SF_FORMAT_WAV | SF_FORMAT_PCM_16);
  choreo::write_file_atomic(p + ".beats", choreo::audio::format_times(x.beats, 4));
  return p;
}
size_t count_entries(const std::string& dir) {
  size_t n = 0;
  for (auto it = fs::directory_iterator(dir); it != fs::directory_iterator(); ++it) ++n;
  return n;
}
}  // namespace

TEST_CASE("cli audio: features on several songs, parallel results identical to serial") {
  const std::string dir = choreo::test::make_temp_dir("cli-feat");
  const std::string a = make_song(dir, "a.wav", 120), b = make_song(dir, "b.wav", 95, 48000, 2);
  std::string out;
  REQUIRE(run_command(choreo_binary() + " features " + a + " " + b + " -o " + dir + "/o1 --jobs 1", &out) == 0);
  CHECK_THAT(out, Catch::Contains("[2/2]"));
  REQUIRE(run_command(choreo_binary() + " features " + a + " " + b + " -o " + dir + "/o2 --jobs 2", &out) == 0);
  for (const char* song : {"a", "b"})
    for (const char* file : {"features.safetensors", "beats.txt", "onsets.txt", "tempo.txt"}) {
      const std::string p1 = dir + "/o1/" + song + "/" + file, p2 = dir + "/o2/" + song + "/" + file;
      REQUIRE(fs::exists(p1));
      CHECK(choreo::read_file(p1) == choreo::read_file(p2));
    }
  CHECK(std::stod(choreo::read_file(dir + "/o1/a/tempo.txt")) == Approx(120).epsilon(0.02));
  CHECK(std::stod(choreo::read_file(dir + "/o1/b/tempo.txt")) == Approx(95).epsilon(0.02));
  fs::remove_all(dir);
}

TEST_CASE("cli audio: colliding names get their folder as prefix") {
  const std::string dir = choreo::test::make_temp_dir("cli-names");
  fs::create_directories(dir + "/C");
  fs::create_directories(dir + "/R");
  const std::string a = make_song(dir + "/C", "1.wav", 120), b = make_song(dir + "/R", "1.wav", 100);
  REQUIRE(run_command(choreo_binary() + " features " + a + " " + b + " -o " + dir + "/out --quiet") == 0);
  CHECK(fs::exists(dir + "/out/C_1/beats.txt"));
  CHECK(fs::exists(dir + "/out/R_1/beats.txt"));
  fs::remove_all(dir);
}

TEST_CASE("cli audio: bad files give one error line each, exit 1, and no output for them") {
  const std::string dir = choreo::test::make_temp_dir("cli-bad");
  const std::string good = make_song(dir, "good.wav", 110);
  std::ofstream(dir + "/empty.wav").close();
  std::ofstream(dir + "/text.wav") << "not audio\n";
  std::vector<float> nan(4410, 0.1f);
  nan[7] = std::nanf("");
  choreo::test::write_audio(dir + "/nan.wav", nan, 44100, 1, SF_FORMAT_WAV | SF_FORMAT_FLOAT);
  std::string out;
  const int rc = run_command(choreo_binary() + " features " + good + " " + dir + "/missing.wav " + dir + "/empty.wav " + dir +
                                 "/text.wav " + dir + "/nan.wav -o " + dir + "/out",
                             &out);
  CHECK(rc == 1);
  CHECK_THAT(out, Catch::Contains("missing.wav: no such file"));
  CHECK_THAT(out, Catch::Contains("empty.wav: empty file"));
  CHECK_THAT(out, Catch::Contains("text.wav: not a readable audio file"));
  CHECK_THAT(out, Catch::Contains("nan.wav: sample 7 is NaN"));
  CHECK(count_entries(dir + "/out") == 1);  // only good/, no temporaries
  CHECK(fs::exists(dir + "/out/good/features.safetensors"));
  CHECK(run_command(choreo_binary() + " beats " + dir + "/text.wav", &out) == 1);
  CHECK_THAT(out, Catch::Contains("text.wav"));
  CHECK(run_command(choreo_binary() + " features " + good, &out) == 2);  // no -o
  CHECK(run_command(choreo_binary() + " features " + good + " -o " + dir + "/x --jobs 0", &out) == 2);
  CHECK(run_command(choreo_binary() + " beats " + good + " --min-bpm 300 --max-bpm 100", &out) == 2);
  CHECK(run_command(choreo_binary() + " beats " + good + " --style waltz", &out) == 2);
  CHECK_THAT(out, Catch::Contains("--style: unknown dance style 'waltz'"));
  CHECK(run_command(choreo_binary() + " beats " + good + " --style W --min-bpm 60", &out) == 2);
  CHECK_THAT(out, Catch::Contains("give it or --min-bpm/--max-bpm, not both"));
  CHECK(run_command(choreo_binary() + " features " + good + " -o " + dir + "/y --style Q", &out) == 2);
  CHECK_FALSE(fs::exists(dir + "/y"));
  fs::remove_all(dir);
}

TEST_CASE("cli audio: truncated FLAC warns by default, fails with --strict and writes nothing") {
  const std::string dir = choreo::test::make_temp_dir("cli-trunc");
  choreo::test::SynthSpec s;
  s.seconds = 10;
  const auto x = choreo::test::synthesize(s);
  choreo::test::write_audio(dir + "/full.flac", x.x, 44100, 1, SF_FORMAT_FLAC | SF_FORMAT_PCM_16);
  choreo::test::truncate_copy(dir + "/full.flac", dir + "/cut.flac", 0.9);
  std::string out;
  CHECK(run_command(choreo_binary() + " features " + dir + "/cut.flac -o " + dir + "/strict --strict", &out) == 1);
  CHECK_THAT(out, Catch::Contains("cut.flac: truncated"));
  CHECK((!fs::exists(dir + "/strict") || count_entries(dir + "/strict") == 0));
  CHECK(run_command(choreo_binary() + " features " + dir + "/cut.flac -o " + dir + "/lenient", &out) == 0);
  CHECK_THAT(out, Catch::Contains("warning"));
  CHECK(fs::exists(dir + "/lenient/cut/beats.txt"));
  fs::remove_all(dir);
}

TEST_CASE("cli audio: beats prints madmom-style times that score well against the truth") {
  const std::string dir = choreo::test::make_temp_dir("cli-beats");
  const std::string song = make_song(dir, "s.wav", 128);
  std::string out;
  REQUIRE(run_command(choreo_binary() + " beats " + song + " -o " + dir + "/est.beats") == 0);
  REQUIRE(run_command(choreo_binary() + " eval-beats --ref " + song + ".beats --est " + dir + "/est.beats", &out) == 0);
  CHECK_THAT(out, Catch::Contains("F-measure"));
  CHECK_THAT(out, Catch::Contains("AMLt"));
  const double f = std::stod(out.substr(out.find("F-measure") + 10));
  CHECK(f >= 0.95);
  REQUIRE(run_command(choreo_binary() + " beats " + song, &out) == 0);
  CHECK(out.find('.') != std::string::npos);
  fs::remove_all(dir);
}

TEST_CASE("cli audio: eval-onsets by hand and its errors") {
  const std::string dir = choreo::test::make_temp_dir("cli-eval");
  choreo::write_file_atomic(dir + "/ref", "0.1\n0.5\n1.0\n");
  choreo::write_file_atomic(dir + "/est", "0.12\n0.56\n0.98\n1.5\n");
  std::string out;
  REQUIRE(run_command(choreo_binary() + " eval-onsets --ref " + dir + "/ref --est " + dir + "/est", &out) == 0);
  CHECK_THAT(out, Catch::Contains("Precision 0.5000"));
  CHECK_THAT(out, Catch::Contains("Recall 0.6667"));
  CHECK_THAT(out, Catch::Contains("F-measure 0.5714"));
  choreo::write_file_atomic(dir + "/bad", "0.1\nxyz\n");
  CHECK(run_command(choreo_binary() + " eval-onsets --ref " + dir + "/bad --est " + dir + "/est", &out) == 1);
  CHECK_THAT(out, Catch::Contains("bad: line 2"));
  CHECK(run_command(choreo_binary() + " eval-beats --ref " + dir + "/ref", &out) == 2);
  fs::remove_all(dir);
}
