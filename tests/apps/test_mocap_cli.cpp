// End-to-end tests of `choreo mocap`: convert, library, stitch and fk-report through the built
// binary, including bad inputs (clear one-line error, non-zero exit, no output).
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include <nlohmann/json.hpp>

#include "motion/bvh.h"
#include "motion/kinematic_beats.h"
#include "motion/metrics.h"
#include "motion/motion_pack.h"
#include "tests/support/shared_data.h"

namespace fs = std::filesystem;
using choreo::test::choreo_binary;
using choreo::test::make_temp_dir;
using choreo::test::run_command;
using choreo::test::shared_path;

namespace {
std::string q(const std::string& s) { return "'" + s + "'"; }
void write(const std::string& path, const std::string& bytes) { std::ofstream(path, std::ios::binary) << bytes; }
std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
// Runs a command expected to fail: non-zero exit, the error on one line (the last; progress lines
// may come before it) naming `name`, no output file and no temporary left behind.
void expect_clean_failure(const std::string& cmd, const std::string& name, const std::string& out_path) {
  std::string out;
  const int rc = run_command(cmd, &out);
  INFO(cmd << "\n" << out);
  CHECK(rc != 0);
  while (!out.empty() && out.back() == '\n') out.pop_back();
  const std::string last = out.substr(out.rfind('\n') == std::string::npos ? 0 : out.rfind('\n') + 1);
  CHECK(last.find(name) != std::string::npos);
  CHECK(last.find("error") != std::string::npos);
  CHECK_FALSE(fs::exists(out_path));
  const fs::path parent = fs::path(out_path).parent_path();
  if (fs::exists(parent))
    for (const auto& e : fs::directory_iterator(parent)) CHECK(e.path().string().find(".tmp") == std::string::npos);
}
}  // namespace

TEST_CASE("mocap cli: convert a capture range to BVH (real data)") {
  const std::string dir = make_temp_dir("conv"), out = dir + "/clip.bvh";
  std::string log;
  const int rc = run_command(choreo_binary() + " mocap convert " + q(shared_path("choreonet/raw_c3d/14.c3d")) + " -o " + q(out) +
                                 " --start 1074 --end 1204",
                             &log);
  INFO(log);
  REQUIRE(rc == 0);
  const choreo::motion::Motion m = choreo::motion::read_bvh(out);
  CHECK(m.frames() == 130);
  CHECK(m.joints() == 21);
  CHECK(m.fps == Approx(80));
  // The dancer stands: the head is about 1.5 m above the toes (Z-up mm after import).
  const auto p = choreo::motion::forward_kinematics(m, 0);
  CHECK(p[4].z() - p[16].z() > 1200);
}

TEST_CASE("mocap cli: bad C3D input fails cleanly with no output (real data)") {
  const std::string dir = make_temp_dir("bad"), out = dir + "/out.bvh";
  const std::string bin = choreo_binary();
  expect_clean_failure(bin + " mocap convert " + q(dir + "/missing.c3d") + " -o " + q(out), "missing.c3d", out);
  write(dir + "/empty.c3d", "");
  expect_clean_failure(bin + " mocap convert " + q(dir + "/empty.c3d") + " -o " + q(out), "empty.c3d", out);
  std::mt19937 rng(2);
  std::string junk(5000, '\0');
  for (char& c : junk) c = static_cast<char>(rng());
  write(dir + "/junk.c3d", junk);
  expect_clean_failure(bin + " mocap convert " + q(dir + "/junk.c3d") + " -o " + q(out), "junk.c3d", out);
  const std::string real = slurp(shared_path("choreonet/raw_c3d/mm_tg_02_1.c3d"));
  write(dir + "/cut.c3d", real.substr(0, real.size() / 2));
  expect_clean_failure(bin + " mocap convert " + q(dir + "/cut.c3d") + " -o " + q(out), "truncated", out);
  // A marker set without a required label: the error names it.
  std::string renamed = real;
  const size_t at = renamed.find("vskvsk:LKNE");
  REQUIRE(at != std::string::npos);
  renamed.replace(at + 7, 4, "ZZZZ");
  write(dir + "/nolabel.c3d", renamed);
  expect_clean_failure(bin + " mocap convert " + q(dir + "/nolabel.c3d") + " -o " + q(out), "missing required markers: LKNE", out);
  // Absurd options are usage errors.
  std::string log;
  CHECK(run_command(bin + " mocap convert " + q(shared_path("choreonet/raw_c3d/mm_tg_02_1.c3d")) + " -o " + q(out) + " --end 99999", &log) == 2);
  CHECK_FALSE(fs::exists(out));
}

TEST_CASE("mocap cli: a malformed BVH pack input and csv rows outside a capture fail cleanly (real data)") {
  const std::string dir = make_temp_dir("lib");
  fs::create_directories(dir + "/data/raw_c3d");
  fs::copy_file(shared_path("choreonet/raw_c3d/mm_tg_02_1.c3d"), dir + "/data/raw_c3d/a.c3d");
  write(dir + "/data/movement_interval.csv",
        "c3d_file,movement_tag,fake_start_frame,fake_end_frame,start_frame,end_frame,beats\na,T-1-1,0,10,0,100,4\na,T-2-1,0,10,200,900,4\n");
  const std::string out = dir + "/pack";
  expect_clean_failure(choreo_binary() + " mocap library --data " + q(dir + "/data") + " -o " + q(out), "outside", out + "/index.json");
  write(dir + "/data/movement_interval.csv",
        "c3d_file,movement_tag,fake_start_frame,fake_end_frame,start_frame,end_frame,beats\na,T-1-1,0,10,0,100,4\nb,T-2-1,0,10,0,90,4\n");
  expect_clean_failure(choreo_binary() + " mocap library --require-all --data " + q(dir + "/data") + " -o " + q(out), "b.c3d", out + "/index.json");
  std::string log;
  REQUIRE(run_command(choreo_binary() + " mocap library --data " + q(dir + "/data") + " -o " + q(out), &log) == 0);
  const auto pack = choreo::motion::MotionPack::load(out);
  CHECK(pack.caus() == std::vector<std::string>{"T-1-1"});
  REQUIRE(pack.no_motion().size() == 1);
  CHECK(pack.no_motion()[0].tag == "T-2-1");
}

TEST_CASE("mocap cli: the shipped pack is small and complete") {
  const std::string dir = choreo::test::source_dir() + "/assets/pack";
  size_t total = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    CHECK(e.file_size() < 5u * 1024 * 1024);
    total += e.file_size();
  }
  CHECK(total <= 10u * 1024 * 1024);
  const auto pack = choreo::motion::MotionPack::load(dir);
  CHECK(pack.caus().size() == 134);
  CHECK(pack.no_motion().size() == 30);
  for (const auto& t : pack.caus()) {
    const auto& i = pack.info(t);
    CHECK(i.beat_anchors.size() == static_cast<size_t>(i.beats) + 1);
    CHECK(pack.clip(t).frames() == i.frames);
  }
}

TEST_CASE("mocap cli: stitch a dance from the shipped pack onto beats, kinematic beats follow the music") {
  const std::string dir = make_temp_dir("stitch"), out = dir + "/dance.bvh";
  std::ofstream beats(dir + "/beats.txt");
  std::vector<double> music;
  for (int k = 0; k < 40; ++k) {
    music.push_back(1.0 + 0.55 * k);
    beats << music.back() << "\n";
  }
  beats.close();
  std::string log;
  const std::string cmd = choreo_binary() + " mocap stitch --cau C-1-1,C-2-1,C-3-1,C-4-1 --beats " + q(dir + "/beats.txt") + " -o " + q(out) +
                          " --timeline " + q(dir + "/t.json");
  REQUIRE(run_command(cmd, &log) == 0);
  const choreo::motion::Motion m = choreo::motion::read_bvh(out);
  const auto pack = choreo::motion::MotionPack::load(choreo::test::source_dir() + "/assets/pack");
  int beats_used = 0;
  for (const char* t : {"C-1-1", "C-2-1", "C-3-1", "C-4-1"}) beats_used += pack.info(t).beats;
  CHECK(m.frames() == static_cast<int>(std::lround(music[static_cast<size_t>(beats_used)] * 80)) + 1);
  // Kinematic beats of the dance sit nearer the music's beats than the same beats shifted by half
  // a period would (beat alignment score, Li et al. 2021).
  std::vector<double> kin;
  for (double f : choreo::motion::kinematic_beats(m)) kin.push_back(f / 80);
  std::vector<double> used(music.begin(), music.begin() + beats_used + 1), shifted;
  for (double t : used) shifted.push_back(t + 0.275);
  const double on = choreo::motion::beat_alignment_score(kin, used, 0.05), off = choreo::motion::beat_alignment_score(kin, shifted, 0.05);
  INFO("BAS on beat " << on << ", half a beat off " << off);
  CHECK(on > off);
  // Bad beats: too few.
  write(dir + "/few.txt", "1.0\n1.5\n");
  expect_clean_failure(choreo_binary() + " mocap stitch --cau C-1-1 --beats " + q(dir + "/few.txt") + " -o " + q(dir + "/x.bvh"), "few.txt", dir + "/x.bvh");
  write(dir + "/bad.bvh", "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0\n");
  CHECK_THROWS_WITH(choreo::motion::read_bvh(dir + "/bad.bvh"), Catch::Contains("bad.bvh: line"));
}

TEST_CASE("mocap cli: exported BVH imports in Blender headless with all bones and frames (real data)") {
  std::string log;
  if (run_command("blender --version", &log) != 0)
    FAIL("Blender is not installed (scripts/setup.sh installs it: apt-get install blender)");
  const std::string dir = make_temp_dir("blender"), out = dir + "/clip.bvh";
  REQUIRE(run_command(choreo_binary() + " mocap convert " + q(shared_path("choreonet/raw_c3d/14.c3d")) + " -o " + q(out) +
                          " --start 2000 --end 2160",
                      &log) == 0);
  const std::string script = choreo::test::source_dir() + "/tools/blender_import_bvh.py";
  const int rc = run_command("blender -b --factory-startup --python-exit-code 1 --python " + q(script) + " -- " + q(out) + " 21 160", &log);
  INFO(log);
  CHECK(rc == 0);
  CHECK(log.find("blender-bvh: ok") != std::string::npos);
  // A wrong expectation must fail: the check can fail.
  CHECK(run_command("blender -b --factory-startup --python-exit-code 1 --python " + q(script) + " -- " + q(out) + " 22 160", &log) != 0);
}

TEST_CASE("mocap cli: stitch refuses beats that start at 35,000 s and tags with a quote, and its timeline is JSON") {
  const std::string dir = make_temp_dir("stitchin"), out = dir + "/dance.bvh", tl = dir + "/t.json";
  std::string late, ok;
  for (int k = 0; k < 40; ++k) {
    late += std::to_string(35000 + 0.5 * k) + "\n";
    ok += std::to_string(1 + 0.5 * k) + "\n";
  }
  write(dir + "/late.txt", late);
  write(dir + "/ok.txt", ok);
  const std::string stitch = "timeout 120 " + choreo_binary() + " mocap stitch -o " + q(out) + " --timeline " + q(tl);
  expect_clean_failure(stitch + " --cau C-1-1,C-2-1 --beats " + q(dir + "/late.txt"), "late.txt: beat 1 is at 35000.000 s", out);
  CHECK_FALSE(fs::exists(tl));
  expect_clean_failure(stitch + " --cau 'C-1-1,C-2\"-1' --beats " + q(dir + "/ok.txt"), "CAU tag 'C-2\"-1'", out);
  CHECK_FALSE(fs::exists(tl));
  std::string log;
  REQUIRE(run_command(stitch + " --cau C-1-1,C-2-1 --beats " + q(dir + "/ok.txt"), &log) == 0);
  const auto j = nlohmann::json::parse(slurp(tl));
  REQUIRE(j.at("clips").size() == 2);
  CHECK(j["clips"][1]["tag"] == "C-2-1");
  CHECK(j["clips"][1]["first_frame"].get<int>() > 0);
  CHECK(j["frames"].get<int>() == choreo::motion::read_bvh(out).frames());
  CHECK(j.at("transitions").size() == 1);
}
