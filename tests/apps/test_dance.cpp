// End-to-end tests of the main job, `choreo dance`, on a shipped CC BY song: outputs, determinism
// for a seed, and bad input (clear error, non-zero exit, no partial output).
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "audio/style_tempo.h"
#include "core/io.h"
#include "motion/bvh.h"
#include "motion/motion_quality.h"
#include "tests/support/shared_data.h"

namespace fs = std::filesystem;
using namespace choreo::test;

namespace {
std::string song() { return source_dir() + "/assets/music/Kevin_MacLeod_-_Vibe_Ace.ogg"; }
std::string dance_cmd(const std::string& args) { return choreo_binary() + " dance " + args; }
}  // namespace

TEST_CASE("dance: a shipped song gives a beat-aligned timeline, a BVH and a page", "[dance]") {
  const std::string out = make_temp_dir("dance") + "/out";
  std::string log;
  REQUIRE(run_command(dance_cmd("'" + song() + "' -o " + out), &log) == 0);
  INFO(log);
  const auto tl = nlohmann::json::parse(choreo::read_file(out + "/timeline.json"));
  REQUIRE(tl["units"].size() >= 5);
  // The style chosen from the music is one the song's tempo is counted at.
  const choreo::audio::TempoRange range = choreo::audio::style_tempo_range(tl["style"].get<std::string>());
  CHECK(tl["tempo_bpm"].get<double>() >= range.min_bpm);
  CHECK(tl["tempo_bpm"].get<double>() <= range.max_bpm);
  // Units tile the beats: each starts where the previous ended, all inside the song.
  std::ifstream bf(out + "/beats.txt");
  std::vector<double> beats;
  for (double b; bf >> b;) beats.push_back(b);
  REQUIRE(beats.size() > 50);
  double prev_end = -1;
  int prev_beat_end = -1;
  for (const auto& u : tl["units"]) {
    const double s = u["start_s"], e = u["end_s"];
    const int fb = u["first_beat"], nb = u["beats"];
    CHECK(e > s);
    CHECK(s == Approx(beats[static_cast<size_t>(fb)]).margin(1e-3));
    CHECK(e == Approx(beats[static_cast<size_t>(fb + nb)]).margin(1e-3));
    if (prev_end >= 0) {
      CHECK(s == Approx(prev_end));
      CHECK(fb == prev_beat_end);
    }
    CHECK(e <= tl["duration_s"].get<double>() + 1e-6);
    prev_end = e;
    prev_beat_end = fb + nb;
    const bool is_pose = std::string(u["tag"]).find("-0-") != std::string::npos;
    const bool first = &u == &tl["units"][0];
    CHECK((!is_pose || first));
  }
  // The BVH parses back and lasts as long as the dance.
  choreo::motion::Motion m = choreo::motion::read_bvh(out + "/dance.bvh");
  CHECK(m.fps == Approx(80));
  CHECK(m.frames() / m.fps >= prev_end - 0.1);
  // The page plays the copied song.
  const std::string page = choreo::read_file(out + "/index.html");
  CHECK(page.find("src=\"music.ogg\"") != std::string::npos);
  CHECK(fs::file_size(out + "/music.ogg") == fs::file_size(song()));
}

TEST_CASE("dance: the same seed gives the same dance, another seed another", "[dance]") {
  const std::string dir = make_temp_dir("dance-seed");
  REQUIRE(run_command(dance_cmd("'" + song() + "' --seed 3 -o " + dir + "/a")) == 0);
  REQUIRE(run_command(dance_cmd("'" + song() + "' --seed 3 --threads 1 -o " + dir + "/b")) == 0);
  REQUIRE(run_command(dance_cmd("'" + song() + "' --seed 4 -o " + dir + "/c")) == 0);
  const std::string a = choreo::read_file(dir + "/a/timeline.json"), b = choreo::read_file(dir + "/b/timeline.json");
  CHECK(a == b);
  CHECK(choreo::read_file(dir + "/a/dance.bvh") == choreo::read_file(dir + "/b/dance.bvh"));
  CHECK(a != choreo::read_file(dir + "/c/timeline.json"));

  // Planting the feet (the default) changes only the transitions, and their feet skate less.
  REQUIRE(run_command(dance_cmd("'" + song() + "' --seed 3 --feet free -o " + dir + "/f")) == 0);
  const auto tp = nlohmann::json::parse(a), tl = nlohmann::json::parse(choreo::read_file(dir + "/f/timeline.json"));
  CHECK(tp["feet"] == "plant");
  CHECK(tl["feet"] == "free");
  CHECK(tp["units"] == tl["units"]);
  const choreo::motion::Motion ma = choreo::motion::read_bvh(dir + "/f/dance.bvh"), mp = choreo::motion::read_bvh(dir + "/a/dance.bvh");
  REQUIRE(ma.frames() == mp.frames());
  int changed = 0;
  for (int f = 0; f < ma.frames(); ++f) {
    bool same = true;
    for (int j = 0; j < ma.joints() && same; ++j) same = ma.q(f, j).angularDistance(mp.q(f, j)) < 1e-3;
    if (same) continue;
    changed++;
    int nearest = 1 << 30;  // a transition's gap is centred on the boundary between two units
    for (const auto& u : tl["units"]) nearest = std::min(nearest, std::abs(f - u["first_frame"].get<int>()));
    INFO("frame " << f);
    CHECK(nearest <= 40);
  }
  CHECK(changed > 0);
  const auto floors = choreo::motion::floor_levels(ma);
  CHECK(choreo::motion::foot_skating(mp, 0, mp.frames() - 1, floors).mean() <
        choreo::motion::foot_skating(ma, 0, ma.frames() - 1, floors).mean());
}

TEST_CASE("dance: bad input gives one clear error, a non-zero exit and no output", "[dance]") {
  const std::string dir = make_temp_dir("dance-bad");
  std::string log;
  // a missing song
  CHECK(run_command(dance_cmd(dir + "/nope.mp3 -o " + dir + "/o1"), &log) != 0);
  CHECK(log.find("nope.mp3") != std::string::npos);
  CHECK_FALSE(fs::exists(dir + "/o1"));
  // a text file named .mp3
  choreo::write_file_atomic(dir + "/text.mp3", "this is not music\n");
  CHECK(run_command(dance_cmd(dir + "/text.mp3 -o " + dir + "/o2"), &log) != 0);
  CHECK(log.find("text.mp3") != std::string::npos);
  CHECK_FALSE(fs::exists(dir + "/o2"));
  // absurd options are usage errors (exit 2)
  CHECK(run_command(dance_cmd("'" + song() + "' --temperature -1 -o " + dir + "/o3"), &log) == 2);
  CHECK(run_command(dance_cmd("'" + song() + "' --style X -o " + dir + "/o3"), &log) == 2);
  CHECK((!log.empty() && log.back() == '\n'));  // a range check after parsing still ends its line
  CHECK(run_command(dance_cmd("'" + song() + "' --bogus"), &log) == 2);
  CHECK(run_command(dance_cmd("'" + song() + "' --feet glued -o " + dir + "/o3"), &log) == 2);
  CHECK(log.find("--feet") != std::string::npos);
  CHECK_FALSE(fs::exists(dir + "/o3"));
  // a missing model file is named
  CHECK(run_command(dance_cmd("'" + song() + "' --model " + dir + "/none.safetensors -o " + dir + "/o4"), &log) != 0);
  CHECK(log.find("none.safetensors") != std::string::npos);
  CHECK_FALSE(fs::exists(dir + "/o4"));
}

TEST_CASE("dance: a failure while writing leaves the output folder as it was", "[dance]") {
  const std::string out = make_temp_dir("dance-keep") + "/out";
  fs::create_directories(out + "/index.html");  // a folder where the page would go
  for (const char* name : {"timeline.json", "dance.bvh", "beats.txt", "music.ogg"})
    choreo::write_file_atomic(out + "/" + name, std::string("old ") + name);
  std::string log;
  CHECK(run_command(dance_cmd("'" + song() + "' -o " + out), &log) != 0);
  CHECK(log.find("index.html") != std::string::npos);
  for (const char* name : {"timeline.json", "dance.bvh", "beats.txt", "music.ogg"})
    CHECK(choreo::read_file(out + "/" + name) == std::string("old ") + name);
  // Nothing is left beside the folder either (no staging folder).
  int entries = 0;
  for (const auto& e : fs::directory_iterator(fs::path(out).parent_path())) entries += e.path() != fs::path(out);
  CHECK(entries == 0);
  // Without the obstacle, the same folder is updated whole.
  fs::remove_all(out + "/index.html");
  REQUIRE(run_command(dance_cmd("'" + song() + "' -o " + out), &log) == 0);
  CHECK(choreo::read_file(out + "/timeline.json").rfind("old", 0) != 0);
  CHECK(fs::is_regular_file(out + "/index.html"));
}
