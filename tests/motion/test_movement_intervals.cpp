// movement_interval.csv: columns found by name in any order, CRLF and blank lines, an empty beat
// count; and each malformed row refused naming the file and line.
#include <catch2/catch.hpp>

#include "motion/movement_intervals.h"

using namespace choreo::motion;

TEST_CASE("movement intervals: columns by name, CRLF, blank lines and empty beats are read") {
  const auto rows = parse_movement_intervals(
      "beats,end_frame,x,start_frame,movement_tag,c3d_file\r\n4,140.5,,12,C-1-1,cap_1\r\n\n,9,,0,T-0-0,cap_2\n", "m.csv");
  REQUIRE(rows.size() == 2);
  CHECK(rows[0].tag == "C-1-1");
  CHECK(rows[0].capture == "cap_1");
  CHECK(rows[0].start_frame == 12);
  CHECK(rows[0].end_frame == 140.5);
  CHECK(rows[0].beats == 4);
  CHECK(rows[1].line == 4);
  CHECK(rows[1].beats == 0);
}

TEST_CASE("movement intervals: malformed rows are refused naming the file and line") {
  const std::string head = "c3d_file,movement_tag,start_frame,end_frame,beats\n";
  auto error = [&](const std::string& body) {
    try {
      parse_movement_intervals(head + body, "m.csv");
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  CHECK_THAT(error("cap,C-1-1,0,10\n"), Catch::StartsWith("m.csv: line 2: 4 fields"));
  CHECK_THAT(error("cap,../x,0,10,4\n"), Catch::StartsWith("m.csv: line 2: CAU tag"));
  CHECK_THAT(error("cap,C-1-1,zero,10,4\n"), Catch::StartsWith("m.csv: line 2: start_frame 'zero' is not a number"));
  CHECK_THAT(error("cap,C-1-1,0,10,2.5\n"), Catch::Contains("not a positive integer"));
  // A frame no capture reaches (the clip cutter counts frames in an int).
  CHECK_THAT(error("cap,C-1-1,0,1e300,4\n"), Catch::StartsWith("m.csv: line 2: end_frame 1e300 is beyond any capture"));
  CHECK_THAT(error(""), Catch::StartsWith("m.csv: no rows"));
}
