// Hostile time files: exactly one time per line (or madmom's time + whole beat number), no hex,
// inf, nan, negative or absurd times, times that increase, a reference that holds times; and the
// evaluation refusing out-of-range times instead of overflowing.
#include <catch2/catch.hpp>

#include <filesystem>

#include "audio/beat_eval.h"
#include "audio/times_io.h"
#include "core/io.h"
#include "tests/support/shared_data.h"

using namespace choreo::audio;
namespace fs = std::filesystem;

namespace {
std::string read_error(const std::string& path, EmptyTimes empty = EmptyTimes::refuse) {
  try {
    read_times(path, empty);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST_CASE("times files: every malformed line is an error naming file and line") {
  const std::string dir = choreo::test::make_temp_dir("timesbad");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"1.0 2.0", "more than one time"}, {"1.0\t2.5", "more than one time"}, {"1.0 2 3", "more than one time"},
      {"1.0 x", "more than one time"},   {"0x10", "not a time"},             {"inf", "not a time"},
      {"nan", "not a time"},             {"1e", "not a time"},               {"1,5", "not a time"},
      {"+1", "not a time"},              {"-0.5", "negative"},               {"1e300", "beyond 24 hours"},
      {"86401", "beyond 24 hours"},      {"0.2", "must increase"},           {"0.5", "must increase"},
      {std::string("1.0\0junk", 8), "NUL byte"}, {std::string("\0", 1), "NUL byte"},
  };
  for (const auto& [line, expect] : cases) {
    const std::string p = dir + "/t.txt";
    choreo::write_file_atomic(p, "# header\n0.5\n" + line + "\n");
    const std::string err = read_error(p);
    INFO("line '" << line << "': " << err);
    CHECK_THAT(err, Catch::Contains(p + ": line 3: ") && Catch::Contains(expect));
    CHECK(err.find('\n') == std::string::npos);
  }
  fs::remove_all(dir);
}

TEST_CASE("times files: decimal forms and madmom's beat numbers read, empty files only when allowed") {
  const std::string dir = choreo::test::make_temp_dir("timesok");
  choreo::write_file_atomic(dir + "/a.txt", "0\n.25\n5e-1\n1.5E0 \r\n2\t3\n  3.25  \n");
  CHECK(read_times(dir + "/a.txt") == std::vector<double>{0, 0.25, 0.5, 1.5, 2, 3.25});
  choreo::write_file_atomic(dir + "/empty.txt", "");
  choreo::write_file_atomic(dir + "/comments.txt", "# nothing here\n\n");
  for (const char* f : {"/empty.txt", "/comments.txt"}) {
    CHECK_THAT(read_error(dir + f), Catch::Contains(dir + f + ": holds no times"));
    CHECK(read_times(dir + f, EmptyTimes::allow).empty());
  }
  // The human annotations shipped with madmom's test data read as they are.
  CHECK(read_times(choreo::test::shared_path("madmom_tests/sample.beats")).size() == 4);
  CHECK(read_times(choreo::test::shared_path("madmom_tests/sample.onsets")).size() == 15);
  fs::remove_all(dir);
}

TEST_CASE("beat eval: times beyond the sane range are refused, never overflowed") {
  CHECK_THROWS_WITH(evaluate_beats({1, 2, 3}, {1, 2, 1e300}), Catch::Contains("estimated time 3"));
  CHECK_THROWS_WITH(evaluate_beats({1, 2, -1}, {1, 2, 3}), Catch::Contains("reference time 3"));
  CHECK_THROWS(evaluate_beats({1, 2, 3}, {1, 2, std::nan("")}));
  CHECK_THROWS(evaluate_onsets({1, 2, 3}, {2, 1}));
  // p_score works in whole-number doubles: a far estimate is simply unmatched.
  CHECK(p_score({1, 2, 3, 4}, {1, 2, 3, 1e300}) == Approx(0.75));
  CHECK(p_score({1, 2, 3, 4}, {1, 2, 3, 1e6}) == Approx(0.75));
}
