// End-to-end: `choreo beats` / `features` with --activations madmom, from madmom's published weights in
// ../shared (must be present): madmom's stored DBN beats and neural-detector onsets on its sample clip,
// and the usage errors.
#include <catch2/catch.hpp>

#include <filesystem>

#include "apps/method/stage1_weights.h"
#include "audio/times_io.h"
#include "core/io.h"
#include "tests/support/shared_data.h"

namespace fs = std::filesystem;
using choreo::test::choreo_binary;
using choreo::test::run_command;

TEST_CASE("cli madmom: beats and features --activations madmom give madmom's DBN beats and onsets on its sample clip") {
  const std::string models = choreo::test::shared_path("madmom_models");
  const std::string wav = choreo::test::shared_path("madmom_tests/sample.wav");
  const std::string dir = choreo::test::make_temp_dir("cli-madmom");
  REQUIRE(run_command(choreo_binary() + " beats " + wav + " --activations madmom --madmom-models " + models + " -o " +
                      dir + "/b.txt") == 0);
  const auto got = choreo::audio::read_times(dir + "/b.txt");
  const auto want = choreo::audio::read_times(choreo::test::shared_path("madmom_tests/sample.dbn_beat_tracker.txt"));
  REQUIRE(got.size() == want.size());
  for (size_t i = 0; i < got.size(); ++i) CHECK(got[i] == Approx(want[i]).margin(1e-9));
  std::string out;
  REQUIRE(run_command(choreo_binary() + " features " + wav + " --activations madmom --madmom-models " + models +
                          " -o " + dir + "/f --quiet",
                      &out) == 0);
  CHECK(choreo::read_file(dir + "/f/sample/beats.txt") == choreo::read_file(dir + "/b.txt"));
  // The onsets come from madmom's neural onset detector in this mode.
  const auto onsets = choreo::audio::read_times(dir + "/f/sample/onsets.txt");
  const auto madmom_onsets = choreo::audio::read_times(choreo::test::shared_path("madmom_tests/sample.onset_detector.txt"));
  REQUIRE(onsets.size() == madmom_onsets.size());
  for (size_t i = 0; i < onsets.size(); ++i) CHECK(onsets[i] == Approx(madmom_onsets[i]).margin(1e-9));
  fs::remove_all(dir);
}

TEST_CASE("cli madmom: usage errors and a models folder without networks") {
  const std::string wav = choreo::test::shared_path("madmom_tests/sample.wav");
  const std::string dir = choreo::test::make_temp_dir("cli-madmom-bad");
  std::string out;
  CHECK(run_command(choreo_binary() + " beats " + wav + " --activations madmom", &out) != 0);
  CHECK_THAT(out, Catch::Contains("--madmom-models"));
  CHECK(run_command(choreo_binary() + " beats " + wav + " --activations rnn", &out) != 0);
  CHECK_THAT(out, Catch::Contains("--activations must be default or madmom"));
  CHECK(run_command(choreo_binary() + " beats " + wav + " --madmom-models " + dir, &out) != 0);
  CHECK_THAT(out, Catch::Contains("needs --activations madmom"));
  CHECK(run_command(choreo_binary() + " beats " + wav + " --activations madmom --madmom-models " + dir + " -o " + dir +
                        "/b.txt",
                    &out) != 0);
  CHECK_THAT(out, Catch::Contains(dir) && Catch::Contains("manifest.json"));
  CHECK(!fs::exists(dir + "/b.txt"));
  fs::remove_all(dir);
}

TEST_CASE("cli madmom: a stage-1 model is fed only the features it learned from") {
  const std::string models = choreo::test::shared_path("madmom_models");
  const std::string wav = choreo::test::shared_path("madmom_tests/sample.wav");
  const std::string shipped = choreo::test::source_dir() + "/assets/models/cau.safetensors";
  const std::string dir = choreo::test::make_temp_dir("cli-madmom-model");
  std::string out;
  // The shipped model learned from the default features: madmom's are refused before any output.
  CHECK(run_command(choreo_binary() + " choreograph " + wav + " --activations madmom --madmom-models " + models +
                        " -o " + dir + "/a",
                    &out) != 0);
  CHECK_THAT(out, Catch::Contains(shipped) && Catch::Contains("learned from default features, not madmom"));
  CHECK(!fs::exists(dir + "/a"));
  // The same weights marked as learned from madmom's features need --activations madmom.
  choreo::method::Stage1Model m = choreo::method::load_stage1_model(shipped);
  std::map<std::string, int> beats;
  for (int t = 0; t < m.vocab.size(); ++t)
    if (m.vocab.is_cau(t)) beats[m.vocab.tags[size_t(t)]] = m.unit_beats[size_t(t)];
  choreo::method::save_stage1_model(dir + "/madmom.safetensors", *m.model, m.vocab, beats, {{"features", "madmom"}});
  CHECK(run_command(choreo_binary() + " choreograph " + wav + " --model " + dir + "/madmom.safetensors -o " + dir + "/b",
                    &out) != 0);
  CHECK_THAT(out, Catch::Contains("learned from madmom features, not default") &&
                      Catch::Contains("--activations madmom --madmom-models DIR"));
  CHECK(!fs::exists(dir + "/b"));
  fs::remove_all(dir);
}
