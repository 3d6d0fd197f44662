// benchmarks/torch_compare.py --table-from: the ratio table of a saved report, without measuring —
// its numbers must be the report's, and a file that is not a report must fail cleanly.
#include <catch2/catch.hpp>

#include <cstdio>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/io.h"
#include "tests/support/shared_data.h"

using namespace choreo::test;

namespace {
std::string script() { return "/usr/bin/python3 '" + source_dir() + "/benchmarks/torch_compare.py'"; }
std::string report() { return source_dir() + "/benchmarks/results/torch_compare.json"; }
}  // namespace

TEST_CASE("torch_compare: --table-from prints the saved report's median and min ratios", "[bench]") {
  std::string out;
  REQUIRE(run_command(script() + " --table-from '" + report() + "'", &out) == 0);
  INFO(out);
  CHECK(out.find("min_ratio@1") != std::string::npos);
  CHECK(out.find("min_ratio@2") != std::string::npos);
  // The cau_train row, recomputed here from the report: ratio = choreo / torch of the medians and of
  // the minima, at 1 and at 2 threads, as printed with 2 decimals.
  const auto j = nlohmann::json::parse(choreo::read_file(report()));
  std::string want = "cau_train";
  for (const char* n : {"1", "2"}) {
    double cm = 0, cmin = 0;
    for (const auto& c : j["choreo"][n]["cases"])
      if (c["name"] == "cau_train") cm = c["median_ms"], cmin = c["min_ms"];
    const auto& t = j["torch"][n]["cases"]["cau_train"];
    const double tm = t["median_ms"], tmin = t["min_ms"];
    REQUIRE(cm > 0);
    char cells[160];
    std::snprintf(cells, sizeof cells, " %11.3f %12.3f %8.2f %12.2f", tm, cm, cm / tm, cmin / tmin);
    want += cells;
  }
  std::istringstream lines(out);
  std::string line, got;
  while (std::getline(lines, line))
    if (line.rfind("cau_train ", 0) == 0) got = line;
  // The row is the name padded to 28 columns, then the cells.
  REQUIRE(got.size() > 28);
  CHECK(got.substr(0, 9) + got.substr(28, want.size() - 9) == want);
}

TEST_CASE("torch_compare: --table-from on a file that is not a report fails with its name", "[bench]") {
  const std::string bad = make_temp_dir("torch_compare") + "/not_a_report.json";
  std::ofstream(bad) << "{\"hello\": 1}";
  std::string out;
  CHECK(run_command(script() + " --table-from '" + bad + "'", &out) != 0);
  INFO(out);
  CHECK(out.find("not_a_report.json") != std::string::npos);
  CHECK(out.find("not a report") != std::string::npos);
}
