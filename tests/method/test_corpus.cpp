// The held-out policies: whole dances only, the last of each type for train-cau's validation, and
// stratified k folds for cross-validation.
#include <catch2/catch.hpp>

#include <map>
#include <set>

#include "apps/method/corpus.h"

using namespace choreo::method;

namespace {
std::vector<ExpertDance> dances_of(const std::vector<std::pair<std::string, int>>& type_ids) {
  std::vector<ExpertDance> out;
  for (const auto& [type, id] : type_ids) {
    ExpertDance d;
    d.type = type;
    d.id = id;
    d.name = "DANCE_" + type + "_" + std::to_string(id);
    out.push_back(d);
  }
  return out;
}
std::vector<const ExpertDance*> ptrs(const std::vector<ExpertDance>& v) {
  std::vector<const ExpertDance*> p;
  for (const ExpertDance& d : v) p.push_back(&d);
  return p;
}
}  // namespace

TEST_CASE("hold_out_last_of_each_type holds out the highest dance_id of every type", "[method]") {
  const auto d = dances_of({{"C", 3}, {"R", 2}, {"C", 11}, {"T", 5}, {"C", 7}, {"R", 1}});
  CHECK(hold_out_last_of_each_type(ptrs(d)) == std::vector<bool>{false, true, true, true, false, false});
}

TEST_CASE("stratified_folds deals whole dances so every fold and every type is balanced", "[method]") {
  std::vector<std::pair<std::string, int>> ids;
  for (int i = 1; i <= 13; ++i) ids.push_back({"C", i});
  for (int i = 1; i <= 9; ++i) ids.push_back({"R", 20 - i});  // out of id order on purpose
  for (int i = 1; i <= 4; ++i) ids.push_back({"T", i});
  const auto d = dances_of(ids);
  for (int k : {2, 3, 5, 26}) {
    INFO("k = " << k);
    const std::vector<int> fold = stratified_folds(ptrs(d), k);
    REQUIRE(fold.size() == d.size());
    std::vector<int> size(static_cast<size_t>(k));
    std::map<std::string, std::vector<int>> per_type;
    for (size_t i = 0; i < d.size(); ++i) {
      REQUIRE(fold[i] >= 0);
      REQUIRE(fold[i] < k);
      size[static_cast<size_t>(fold[i])]++;
      per_type[d[i].type].resize(static_cast<size_t>(k));
      per_type[d[i].type][static_cast<size_t>(fold[i])]++;
    }
    CHECK(*std::max_element(size.begin(), size.end()) - *std::min_element(size.begin(), size.end()) <= 1);
    for (const auto& [type, counts] : per_type)  // a type's dances spread as evenly as they can
      CHECK(*std::max_element(counts.begin(), counts.end()) - *std::min_element(counts.begin(), counts.end()) <= 1);
    CHECK(stratified_folds(ptrs(d), k) == fold);  // deterministic
  }
  CHECK_THROWS_WITH(stratified_folds(ptrs(d), 1), Catch::Contains("k = 1"));
  CHECK_THROWS_WITH(stratified_folds(ptrs(d), 27), Catch::Contains("27"));
}

TEST_CASE("choreography JSON: malformed dances are refused naming the file and the dance", "[method]") {
  const std::string ok =
      R"([{"name":"DANCE_C_1","dance_type":"C","dance_id":1,"start_pos":10,"end_pos":410,"movements":["C-1-1","C-2-1"],"durations":[4,8.0]}])";
  const std::vector<ExpertDance> d = parse_expert_dances(ok, "C.json");
  REQUIRE(d.size() == 1);
  CHECK(d[0].total_beats() == 12);
  CHECK(d[0].beat_period_s() == Approx(400 / 25.0 / 12));
  auto error = [](const std::string& text) {
    try {
      parse_expert_dances(text, "C.json");
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  // A dance that is not an object: the error names it by its position (finding its name threw
  // before). Messages are "<file>: <dance>/<field> ..." (the dataset readers' wording).
  CHECK_THAT(error("[1]"), Catch::StartsWith("C.json: dance 1/"));
  CHECK_THAT(error(R"([{"name":"D","dance_type":"C","dance_id":1e20,"start_pos":0,"end_pos":1,"movements":[],"durations":[]}])"),
             Catch::StartsWith("C.json: D/dance_id is ") && Catch::Contains("1e+20"));
  // Frames whose difference overflows an int.
  CHECK_THAT(error(R"([{"name":"D","dance_type":"C","dance_id":1,"start_pos":-2147483648,"end_pos":2147483647,"movements":[],"durations":[]}])"),
             Catch::Contains("start_pos is -2147483648"));
  // A name with a line break is shown escaped, so the message stays on one line.
  const std::string multi = error(R"([{"name":"a\nb","dance_type":"C","dance_id":1,"start_pos":0,"end_pos":1,"movements":["X"],"durations":[0]}])");
  CHECK_THAT(multi, Catch::StartsWith("C.json: a\\nb/"));
  CHECK(multi.find('\n') == std::string::npos);
  CHECK_THAT(error("[{"), Catch::StartsWith("C.json: not valid JSON (") && !Catch::Contains("[json.exception"));
}
