// The per-song output folder: self-describing safetensors with metadata, madmom-style text files,
// atomic replacement.
#include <catch2/catch.hpp>

#include <filesystem>

#include "audio/feature_files.h"
#include "audio/times_io.h"
#include "core/io.h"
#include "core/safetensors.h"
#include "tests/audio/synth.h"
#include "tests/support/shared_data.h"

using namespace choreo::audio;
namespace fs = std::filesystem;

TEST_CASE("feature files: safetensors features + metadata, beats.txt, onsets.txt, tempo.txt") {
  const std::string dir = choreo::test::make_temp_dir("ff");
  choreo::test::SynthSpec spec;
  spec.seconds = 6;
  spec.pad = {60, 64, 67};
  const auto s = choreo::test::synthesize(spec);
  const SongFeatures f = extract_features(s.x);
  DecodedInfo info;
  info.source_rate = 48000;
  info.source_channels = 2;
  write_song_outputs(dir, "song", f, "/music/song.wav", info);
  const choreo::SafetensorsFile st = choreo::load_safetensors(dir + "/song/features.safetensors");
  const choreo::Tensor& m = st.at("features");
  REQUIRE(m.dim() == 2);
  CHECK(m.size(0) == f.frames);
  CHECK(m.size(1) == 14);
  const std::vector<float> want = f.model_input();
  const std::vector<float> got = m.to_vector();
  CHECK(got == want);
  CHECK(st.at("chroma").size(0) == f.chroma_frames);
  CHECK(st.metadata.at("fps") == "100");
  CHECK(st.metadata.at("chroma_fps") == "10");
  CHECK(st.metadata.at("sample_rate") == "44100");
  CHECK(st.metadata.at("source_sample_rate") == "48000");
  CHECK(st.metadata.at("source") == "/music/song.wav");
  CHECK(st.metadata.at("format") == kFeatureFormat);
  CHECK(st.metadata.at("channels").rfind("chroma_C,chroma_C#,", 0) == 0);
  CHECK(std::stod(st.metadata.at("tempo")) == Approx(f.tempo).margin(0.01));
  const auto beats = read_times(dir + "/song/beats.txt");
  REQUIRE(beats.size() == f.beats.size());
  for (size_t i = 0; i < beats.size(); ++i) CHECK(beats[i] == Approx(f.beats[i]).margin(0.005));
  CHECK(read_times(dir + "/song/onsets.txt").size() == f.onsets.size());
  CHECK(std::stod(choreo::read_file(dir + "/song/tempo.txt")) == Approx(f.tempo).margin(0.01));
  // Rewriting replaces the folder and leaves no temporaries behind.
  write_song_outputs(dir, "song", f, "/music/song.wav", info);
  int entries = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    ++entries;
    CHECK(e.path().filename() == "song");
  }
  CHECK(entries == 1);
  fs::remove_all(dir);
}

TEST_CASE("times io: madmom and mir_eval files read, garbage refused with the line number") {
  const std::string dir = choreo::test::make_temp_dir("times");
  choreo::write_file_atomic(dir + "/a.beats", "# comment\n0.0913\t1\n0.7997 2\n\n1.48\n");
  CHECK(read_times(dir + "/a.beats") == std::vector<double>{0.0913, 0.7997, 1.48});
  choreo::write_file_atomic(dir + "/b.beats", "0.5\nbanana\n");
  CHECK_THROWS_WITH(read_times(dir + "/b.beats"), Catch::Contains("b.beats: line 2"));
  choreo::write_file_atomic(dir + "/c.beats", "0.5\n0.4\n");
  CHECK_THROWS_WITH(read_times(dir + "/c.beats"), Catch::Contains("c.beats: line 2") && Catch::Contains("must increase"));
  CHECK(format_times({0.1, 1.234}) == "0.10\n1.23\n");
  fs::remove_all(dir);
}
