// `choreo eval-cau` end to end on the real corpus, at a tiny budget (2 folds, 1 epoch, 1 sample):
// every dance with music is held out once and every row of the report is a BLEU score.
#include <catch2/catch.hpp>

#include <set>

#include <nlohmann/json.hpp>

#include "core/io.h"
#include "tests/support/shared_data.h"

using namespace choreo::test;

TEST_CASE("eval-cau: the stage-1 protocol runs on the real corpus and reports every row (real data)", "[eval-cau]") {
  const std::string data = shared_path("choreonet");
  const std::string dir = make_temp_dir("eval-cau");
  // The feature cache is shared with the other tests that read the corpus (it is keyed by content).
  std::string log;
  const int rc = run_command(choreo_binary() + " eval-cau --data " + data + " --cache feature-cache --folds 2 --epochs 1" +
                                 " --samples 1 --json " + dir + "/r.json --markdown " + dir + "/r.md",
                             &log);
  INFO(log);
  REQUIRE(rc == 0);
  const auto r = nlohmann::json::parse(choreo::read_file(dir + "/r.json"));
  REQUIRE(r["dances"].size() >= 40);  // the dances with decodable music
  std::set<std::string> names;
  for (const auto& d : r["dances"]) {
    names.insert(d["name"].get<std::string>());
    CHECK(d["span_beats"].get<int>() > 8);
    CHECK(d["reference_units"].get<int>() > 3);
  }
  CHECK(names.size() == r["dances"].size());  // each held out exactly once
  REQUIRE(r["rows"].size() == 7);
  for (const auto& row : r["rows"])
    for (const char* key : {"bleu_single", "bleu_multi"})
      for (double b : row[key]) {
        CHECK(b >= 0);
        CHECK(b <= 1);
      }
  const std::string md = choreo::read_file(dir + "/r.md");
  CHECK(md.find("| bigram | none | greedy |") != std::string::npos);
  CHECK(md.find("0.704") != std::string::npos);  // the paper's Table 1 beside ours
}
