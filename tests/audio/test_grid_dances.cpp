// The tempo evaluation's reader of the ChoreoNet choreographies refuses fields out of range and
// malformed JSON with the file and the dance/field named in words.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include "audio/tempo_eval.h"
#include "tests/support/shared_data.h"

using namespace choreo::audio;

namespace {
std::string error_of(const std::string& dir) {
  try {
    read_grid_dances(dir);
  } catch (const std::exception& e) {
    return e.what();
  }
  FAIL("no error was raised");
  return "";
}
}  // namespace

TEST_CASE("grid dances: out-of-range or mistyped fields are refused as file: dance/field", "[audio][tempo]") {
  const std::string dir = choreo::test::make_temp_dir("grid");
  std::filesystem::create_directories(dir + "/choreography");
  for (const char* t : {"R", "T", "W"}) std::ofstream(dir + "/choreography/" + t + ".json") << "[]";
  const std::string c = dir + "/choreography/C.json";
  auto dance = [&](const std::string& start, const std::string& end, const std::string& durations) {
    std::ofstream(c) << R"([{"dance_id": 1, "start_pos": )" << start << R"(, "end_pos": )" << end << R"(, "durations": )" << durations << "}]";
  };
  dance("100", "350", "[4, 4]");
  REQUIRE(read_grid_dances(dir).size() == 1);
  CHECK(read_grid_dances(dir)[0].bpm() == Approx(48));
  struct Case { const char *start, *end, *durations, *expect; };
  for (const Case& k : {Case{"-100000", "350", "[4]", "dance 1/start_pos is -100000"}, Case{"100", "350000", "[4]", "dance 1/end_pos is 350000"},
                        Case{"100", "50", "[4]", "dance 1/end_pos is 50"}, Case{"\"100\"", "350", "[4]", "dance 1/start_pos is a string"},
                        Case{"100", "350", "[4, -1]", "dance 1/durations[1] is -1"}, Case{"100", "350", "[]", "dance 1/durations is not a list"}}) {
    dance(k.start, k.end, k.durations);
    INFO(k.expect);
    const std::string e = error_of(dir);
    INFO(e);
    CHECK(e.rfind(c + ": " + k.expect, 0) == 0);
  }
  std::ofstream(c) << "[{";
  const std::string e = error_of(dir);
  CHECK(e.rfind(c + ": not valid JSON", 0) == 0);
  CHECK(e.find("json.exception") == std::string::npos);
}
