// The dataset readers refuse what no dance is: movement_interval.csv rows and choreography fields
// out of range are errors naming the file and the row (or dance/field), and both readers of the csv
// (the clip library's and stage 1's vocabulary) parse it by one rule, whatever its line endings.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include "apps/method/choreography.h"
#include "motion/cau_library.h"
#include "tests/support/shared_data.h"
#include "tests/support/error_of.h"

namespace fs = std::filesystem;
using namespace choreo::method;
using choreo::test::error_of;
using choreo::test::make_temp_dir;
using choreo::test::shared_path;

namespace {

void write(const std::string& path, const std::string& bytes) { std::ofstream(path, std::ios::binary) << bytes; }

// A dataset folder with `csv` as movement_interval.csv and `dances` as C.json (R, T, W empty).
std::string dataset(const std::string& csv, const std::string& dances = "[]") {
  const std::string dir = make_temp_dir("readers");
  fs::create_directories(dir + "/choreography");
  write(dir + "/movement_interval.csv", csv);
  write(dir + "/choreography/C.json", dances);
  for (const char* t : {"R", "T", "W"}) write(dir + "/choreography/" + t + ".json", "[]");
  return dir;
}

const std::string kHeader = "c3d_file,movement_tag,fake_start_frame,fake_end_frame,start_frame,end_frame,beats";

std::string crlf(const std::string& lf) {
  std::string out;
  for (char c : lf) out += c == '\n' ? std::string("\r\n") : std::string(1, c);
  return out;
}


// One dance of C.json with the given start/end and movement list.
std::string dance_json(const std::string& start, const std::string& end, const std::string& moves, const std::string& durations) {
  return R"([{"name": "DANCE_C_1", "dance_type": "C", "dance_id": 1, "start_pos": )" + start + R"(, "end_pos": )" + end +
         R"(, "movements": )" + moves + R"(, "durations": )" + durations + "}]";
}

}  // namespace

TEST_CASE("movement_interval.csv: LF and CRLF files read the same in both readers", "[method][readers]") {
  // The last row has an empty beat count, as the dataset's duplicate T-0-0 row does: with LF
  // endings its last field is empty, which a split on ',' alone drops.
  const std::string lf = kHeader + "\n14,T-1-1,0,1,10,140,4\n14,T-2-1,0,1,150,200,2\n17,T-1-1,0,1,300,400,\n";
  for (const std::string& text : {lf, crlf(lf)}) {
    const std::string dir = dataset(text);
    const auto rows = choreo::motion::read_movement_intervals(dir + "/movement_interval.csv");
    REQUIRE(rows.size() == 3);
    CHECK(rows[0].tag == "T-1-1");
    CHECK(rows[1].beats == 2);
    CHECK(rows[2].beats == 0);
    std::map<std::string, int> beats;
    const auto tags = load_cau_tags(dir, &beats);
    CHECK(tags == std::vector<std::string>{"T-1-1", "T-2-1", "T-1-1"});
    CHECK(beats == std::map<std::string, int>{{"T-1-1", 4}, {"T-2-1", 2}});
  }
}

TEST_CASE("movement_interval.csv: a beat count or frame range out of range names the file and line", "[method][readers]") {
  for (const char* bad : {"-3", "1e9", "0", "2.5", "65", "0x4", "four"}) {
    INFO("beats " << bad);
    const std::string dir = dataset(kHeader + "\n14,T-1-1,0,1,10,140,4\n14,T-2-1,0,1,150,200," + bad + "\n");
    const std::string csv = dir + "/movement_interval.csv";
    for (const std::string& e : {error_of([&] { load_cau_tags(dir); }),
                                 error_of([&] { choreo::motion::read_movement_intervals(csv); })}) {
      CHECK(e.find(csv + ": line 3: beats '" + bad + "'") != std::string::npos);
      CHECK(e.find("1..64") != std::string::npos);
    }
  }
  for (const char* range : {"-5,100", "100,99", "0,400000", "0,6000"}) {
    INFO("frames " << range);
    const std::string dir = dataset(kHeader + "\n14,T-1-1,0,1," + range + ",4\n");
    CHECK(error_of([&] { load_cau_tags(dir); }).find(dir + "/movement_interval.csv: line 2: frame range") != std::string::npos);
  }
}

TEST_CASE("choreography JSON: fields out of range are refused as file: dance/field", "[method][readers]") {
  const std::string csv = kHeader + "\n14,C-1-1,0,1,10,140,4\n";
  const std::string ok_moves = R"(["START", "C-1-1", "C-1-1"])", ok_durations = "[2, 4, 4]";
  {
    const auto dances = load_expert_dances(dataset(csv, dance_json("100", "350", ok_moves, ok_durations)));
    REQUIRE(dances.size() == 1);
    CHECK(dances[0].total_beats() == 10);
  }
  struct Case {
    std::string start, end, moves, durations, expect;
  };
  const Case cases[] = {
      {"-100000", "350", ok_moves, ok_durations, "DANCE_C_1/start_pos is -100000, out of range"},
      {"100", "350000", ok_moves, ok_durations, "DANCE_C_1/end_pos is 350000, out of range"},
      {"100", "3.5e5", ok_moves, ok_durations, "DANCE_C_1/end_pos is a number with a fraction"},
      {"\"100\"", "350", ok_moves, ok_durations, "DANCE_C_1/start_pos is a string"},
      {"100", "350", "[]", "[]", "DANCE_C_1/movements is empty"},
      {"100", "350", ok_moves, "[2, 4]", "DANCE_C_1/movements has 3 units but durations 2"},
      {"100", "350", ok_moves, "[2, -4, 4]", "DANCE_C_1/durations[1] is -4, out of range"},
      {"100", "350", ok_moves, "[2, 0, 4]", "DANCE_C_1/durations[1] is 0, out of range"},
      {"100", "350", R"(["START", 7, "C-1-1"])", ok_durations, "DANCE_C_1/movements[1] is an integer"},
      {"100", "350", R"(["START", "C-1-1\"x", "C-1-1"])", ok_durations, "DANCE_C_1/movements[1]: CAU tag"},
      {"100", "101", ok_moves, ok_durations, "beat, outside 0.1..2 s"},  // 10 beats in 40 ms
  };
  for (const Case& c : cases) {
    const std::string dir = dataset(csv, dance_json(c.start, c.end, c.moves, c.durations));
    const std::string e = error_of([&] { load_expert_dances(dir); });
    INFO(e);
    CHECK(e.rfind(dir + "/choreography/C.json: ", 0) == 0);
    CHECK(e.find(c.expect) != std::string::npos);
    CHECK(e.find("json.exception") == std::string::npos);
  }
  const std::string dir = dataset(csv, "[]");
  CHECK(error_of([&] { load_expert_dances(dir); }).find("hold no dance") != std::string::npos);
  write(dir + "/choreography/C.json", "[{\"name\": ");
  const std::string e = error_of([&] { load_expert_dances(dir); });
  CHECK(e.find("C.json: not valid JSON") != std::string::npos);
  CHECK(e.find("json.exception") == std::string::npos);
}

TEST_CASE("the dataset readers accept the real ChoreoNet data within their bounds (real data)", "[method][readers]") {
  const std::string dir = fs::path(shared_path("choreonet/movement_interval.csv")).parent_path().string();
  std::map<std::string, int> beats;
  const auto tags = load_cau_tags(dir, &beats);
  CHECK(tags.size() == 165);
  CHECK(beats.size() == 164);
  const auto dances = load_expert_dances(dir);
  CHECK(dances.size() == 57);
  CHECK(choreo::motion::read_choreography_tags(dir + "/choreography").size() > 100);
}
