// Hostile motion packs and beat lists: out-of-range index fields, corrupt or swapped clip files,
// duplicate and unsafe tags (refused by the writer before it writes anything, and by the reader),
// beats too close together for stitching, and --cau lists with no or unsafe tags.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "core/io.h"
#include "motion/cau_list.h"
#include "motion/motion_pack.h"
#include "motion/stitch.h"
#include "tests/motion/synthetic_library.h"
#include "tests/support/shared_data.h"

using namespace choreo::motion;
using choreo::test::synthetic_library;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {
std::string load_error(const std::string& dir) {
  try {
    MotionPack::load(dir);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

// A fresh copy of the synthetic pack with `edit` applied to its index.
std::string edited_pack(const std::string& tag, const std::function<void(json&)>& edit) {
  const std::string dir = choreo::test::make_temp_dir(tag);
  write_motion_pack(synthetic_library(), dir, "test");
  json idx = json::parse(choreo::read_file(dir + "/index.json"));
  edit(idx);
  choreo::write_file_atomic(dir + "/index.json", idx.dump(1));
  return dir;
}
}  // namespace

TEST_CASE("pack: beats too close for one frame per unit are refused, not a crash") {
  const std::string dir = choreo::test::make_temp_dir("packclose");
  write_motion_pack(synthetic_library(), dir, "test");
  const MotionPack pack = MotionPack::load(dir);
  std::vector<double> beats;
  for (int k = 0; k <= 13; ++k) beats.push_back(0.001 * k);
  CHECK_THROWS_WITH(stitch_dance(pack, {"C-1-1", "C-2-1", "R-1-1"}, beats), Catch::Contains("CAU 1 (C-1-1)") && Catch::Contains("too close"));
  for (int k = 0; k <= 13; ++k) beats[static_cast<size_t>(k)] = 0.5 * k;  // the same units on a sane pulse stitch
  CHECK(stitch_dance(pack, {"C-1-1", "C-2-1", "R-1-1"}, beats).motion.frames() == std::lround(6.0 * 80) + 1);
  fs::remove_all(dir);
}

TEST_CASE("pack: a late first beat or a long pause is refused before any frame is made") {
  // Frame 0 is the music's start and the first pose is held until the first beat: beats starting
  // at 35,000 s would make a 2.8-million-frame dance out of 14 beat times.
  const std::string dir = choreo::test::make_temp_dir("packlate");
  write_motion_pack(synthetic_library(), dir, "test");
  const MotionPack pack = MotionPack::load(dir);
  const std::vector<std::string> units = {"C-1-1", "C-2-1", "R-1-1"};
  auto pulse = [](double start, double period) {
    std::vector<double> b;
    for (int k = 0; k <= 13; ++k) b.push_back(start + period * k);
    return b;
  };
  CHECK_THROWS_WITH(stitch_dance(pack, units, pulse(35000, 0.5)), Catch::StartsWith("beat 1 is at 35000.000 s") && Catch::Contains("at most 10 minutes"));
  CHECK_THROWS_WITH(stitch_dance(pack, units, pulse(601, 0.5)), Catch::StartsWith("beat 1 is at 601.000 s"));
  std::vector<double> pause = pulse(1, 0.5);
  for (size_t k = 5; k < pause.size(); ++k) pause[k] += 3600;  // an hour between beats 5 and 6
  CHECK_THROWS_WITH(stitch_dance(pack, units, pause), Catch::StartsWith("beats 5 and 6 are 3600.500 s apart"));
  // Within the bounds the intro is held and the dance ends on its last beat.
  CHECK(stitch_dance(pack, units, pulse(599, 0.5)).motion.frames() == std::lround((599 + 6.0) * 80) + 1);
  CHECK(stitch_dance(pack, units, pulse(1, 9.5)).motion.frames() == std::lround((1 + 9.5 * 12) * 80) + 1);
  // A tag that could not be a file name or a JSON string is refused as a tag.
  CHECK_THROWS_WITH(stitch_dance(pack, {"C-1-1", "C-2\"-1"}, pulse(1, 0.5)), Catch::StartsWith("CAU tag 'C-2\"-1'"));
  fs::remove_all(dir);
}

TEST_CASE("pack: index fields out of range are refused naming index.json") {
  struct Case { const char* what; std::function<void(json&)> edit; const char* expect; };
  const std::vector<Case> cases = {
      {"tiny fps", [](json& i) { i["fps"] = 1e-9; }, "fps"},
      {"huge fps", [](json& i) { i["fps"] = 1e9; }, "fps"},
      {"float frames", [](json& i) { i["caus"][0]["frames"] = 1e300; }, "frames"},
      {"negative frames", [](json& i) { i["caus"][0]["frames"] = -5; }, "frames"},
      {"one frame", [](json& i) { i["caus"][0]["frames"] = 1; }, "frames"},
      {"huge offset", [](json& i) { i["caus"][0]["offset"] = 1e300; }, "offset"},
      {"beats", [](json& i) { i["caus"][0]["beats"] = 100000; }, "beats"},
      {"anchors backwards", [](json& i) { i["caus"][0]["beat_anchors"][1] = -3.0; }, "anchors"},
      {"no-motion beats", [](json& i) { i["no_motion"][0]["beats"] = -1; }, "beats"},
      {"joint dropped", [](json& i) { i["skeleton"]["names"].erase(20); i["skeleton"]["parents"].erase(20); }, "21-joint"},
      {"capture offset", [](json& i) { i["captures"]["synth"]["offsets_mm"][2] = json::array({0, 0, nullptr}); }, "index.json"},
      {"old version", [](json& i) { i["version"] = 1; }, "version"},
      {"huge parent", [](json& i) { i["skeleton"]["parents"][3] = 6e81; }, "skeleton parents[3]' is 6e+81"},
  };
  for (const Case& c : cases) {
    const std::string dir = edited_pack("packfield", c.edit);
    const std::string err = load_error(dir);
    INFO(c.what << ": " << err);
    CHECK_THAT(err, Catch::Contains(dir + "/index.json") && Catch::Contains(c.expect));
    CHECK(err.find('\n') == std::string::npos);
    CHECK(err.find("[json.exception") == std::string::npos);
    fs::remove_all(dir);
  }
}

TEST_CASE("pack: index fields of the wrong type are refused in words, naming index.json and the field") {
  struct Case { const char* what; std::function<void(json&)> edit; const char* expect; };
  const std::vector<Case> cases = {
      {"numeric tag", [](json& i) { i["caus"][0]["tag"] = 5; }, "caus[0]: tag is an integer"},
      {"missing capture", [](json& i) { i["caus"][0].erase("capture"); }, "caus[0]: capture is missing"},
      {"string anchors", [](json& i) { i["caus"][0]["beat_anchors"] = "0,1"; }, "caus[0]: type must be array"},
      {"no-motion reason", [](json& i) { i["no_motion"][0]["reason"] = json::array(); }, "reason is an array"},
      {"string fps", [](json& i) { i["fps"] = "80"; }, "type must be number, but is string"},
  };
  for (const Case& c : cases) {
    const std::string dir = edited_pack("packtype", c.edit);
    const std::string err = load_error(dir);
    INFO(c.what << ": " << err);
    CHECK_THAT(err, Catch::StartsWith(dir + "/index.json: ") && Catch::Contains(c.expect));
    CHECK(err.find("json.exception") == std::string::npos);
    fs::remove_all(dir);
  }
}

TEST_CASE("pack: a zeroed, bit-flipped or foreign clip file is refused by its checksum") {
  const std::string dir = choreo::test::make_temp_dir("packsum");
  write_motion_pack(synthetic_library(), dir, "test");
  REQUIRE(load_error(dir).empty());
  const std::string path = dir + "/clips_C.bin", good = choreo::read_file(path);
  std::string bad = good;
  bad[bad.size() / 2] = static_cast<char>(bad[bad.size() / 2] ^ 0x10);
  choreo::write_file_atomic(path, bad);
  CHECK_THAT(load_error(dir), Catch::Contains(path) && Catch::Contains("checksum"));
  choreo::write_file_atomic(path, std::string(good.size(), '\0'));
  CHECK_THAT(load_error(dir), Catch::Contains(path) && Catch::Contains("checksum"));
  choreo::write_file_atomic(path, good + "x");
  CHECK_THAT(load_error(dir), Catch::Contains(path) && Catch::Contains("bytes"));
  choreo::write_file_atomic(path, good);
  CHECK(load_error(dir).empty());
  fs::remove_all(dir);
}

TEST_CASE("pack: duplicate and unsafe tags in an index are refused") {
  for (const auto& edit : std::vector<std::function<void(json&)>>{
           [](json& i) { i["caus"][1]["tag"] = i["caus"][0]["tag"]; },
           [](json& i) { i["no_motion"][0]["tag"] = i["caus"][0]["tag"]; },
           [](json& i) { i["caus"][0]["tag"] = "../C-1-1"; },
           [](json& i) { i["caus"][0]["tag"] = "C-1\"-1"; },
           [](json& i) { i["caus"][0]["file"] = "../clips_C.bin"; },
       }) {
    const std::string dir = edited_pack("packtag", edit);
    const std::string err = load_error(dir);
    INFO(err);
    CHECK_THAT(err, Catch::Contains(dir + "/index.json"));
    fs::remove_all(dir);
  }
}

TEST_CASE("pack: the writer refuses unsafe or duplicate tags before writing anything") {
  for (const std::string tag : {"..-1-1", "C/1-1", "C-\"1-1", "", "-C-1", "1-1-1"}) {
    CauLibrary lib = synthetic_library();
    lib.clips[2].tag = tag;
    lib.clips[2].dance_type = cau_dance_type(tag);
    const std::string dir = choreo::test::make_temp_dir("packw") + "/out";
    INFO("tag '" << tag << "'");
    CHECK_THROWS_WITH(write_motion_pack(lib, dir, "test"), Catch::Contains(dir + ": not written"));
    CHECK_FALSE(fs::exists(dir));
  }
  CauLibrary lib = synthetic_library();
  lib.clips[1].tag = lib.clips[0].tag;
  const std::string dir = choreo::test::make_temp_dir("packdup") + "/out";
  CHECK_THROWS_WITH(write_motion_pack(lib, dir, "test"), Catch::Contains("twice"));
  CHECK_FALSE(fs::exists(dir));
  lib = synthetic_library();
  lib.no_motion.push_back({"W-1-1", "listed twice", 2});
  CHECK_THROWS_WITH(write_motion_pack(lib, dir, "test"), Catch::Contains("twice"));
}

TEST_CASE("pack: the shipped pack loads and every clip decodes") {
  const MotionPack pack = MotionPack::load(choreo::test::source_dir() + "/assets/pack");
  REQUIRE(pack.caus().size() > 100);
  for (const auto& t : pack.caus()) CHECK(pack.clip(t).frames() == pack.info(t).frames);
}

TEST_CASE("pack: a --cau list splits on commas and white space, and refuses what is not a CAU tag") {
  CHECK(parse_cau_list("C-1-1, C-2-1\r\nR-1-1\t,,W-3-2\n", "list") == std::vector<std::string>{"C-1-1", "C-2-1", "R-1-1", "W-3-2"});
  CHECK_THROWS_WITH(parse_cau_list(" ,\n\t", "list.txt"), Catch::StartsWith("list.txt: no CAU tags"));
  CHECK_THROWS_WITH(parse_cau_list("C-1-1,../clips", "list.txt"), Catch::StartsWith("list.txt: entry 2: ") && Catch::Contains("'../clips'"));
  CHECK_THROWS_WITH(parse_cau_list("1-C-1", "option --cau"), Catch::StartsWith("option --cau: entry 1: ") && Catch::Contains("letter"));
  CHECK_THROWS_AS(parse_cau_list(std::string("C-1-1\0x", 7), "list"), std::invalid_argument);
}
