// End-to-end tests of `choreo choreograph` (stage 1 alone) on a shipped song: any dance type,
// waltz included, and the user's control over the moves with --include / --exclude.
#include <catch2/catch.hpp>

#include <filesystem>
#include <set>

#include <nlohmann/json.hpp>

#include "core/io.h"
#include "tests/support/shared_data.h"

namespace fs = std::filesystem;
using namespace choreo::test;

namespace {
std::string song() { return source_dir() + "/assets/music/Kevin_MacLeod_-_Vibe_Ace.ogg"; }
nlohmann::json choreograph(const std::string& args, const std::string& out) {
  std::string log;
  const int rc = run_command(choreo_binary() + " choreograph '" + song() + "' -o " + out + " " + args, &log);
  INFO(log);
  REQUIRE(rc == 0);
  return nlohmann::json::parse(choreo::read_file(out + "/timeline.json"));
}
}  // namespace

TEST_CASE("choreograph: every named style, waltz included, tiles the song's beats", "[choreograph]") {
  const std::string dir = make_temp_dir("choreograph");
  for (const std::string style : {"C", "R", "T", "W"}) {
    INFO("style " << style);
    const auto tl = choreograph("--style " + style, dir + "/" + style);
    CHECK(tl["style"] == style);
    REQUIRE(tl["units"].size() >= 5);
    int next = 0;
    for (const auto& u : tl["units"]) {
      CHECK(std::string(u["tag"]).substr(0, 1) == style);
      CHECK(u["first_beat"].get<int>() == next);
      next += u["beats"].get<int>();
    }
  }
}

TEST_CASE("choreograph: --exclude bans moves, --include limits the choice, unknown tags are refused", "[choreograph]") {
  const std::string dir = make_temp_dir("choreograph-control");
  const auto free = choreograph("--style C --temperature 0", dir + "/free");
  std::set<std::string> used;
  for (const auto& u : free["units"]) used.insert(u["tag"]);
  REQUIRE(used.size() >= 2);
  std::string banned;
  for (const auto& t : used) banned += (banned.empty() ? "" : ",") + t;
  // Banning every move the free run used forces other moves.
  const auto ex = choreograph("--style C --temperature 0 --exclude " + banned, dir + "/ex");
  REQUIRE(ex["units"].size() >= 1);
  for (const auto& u : ex["units"]) CHECK(used.count(u["tag"]) == 0);
  // Allowing only six moves keeps to those six.
  const std::string six = "C-1-1,C-2-1,C-3-1,C-4-1,C-5-1,C-6-1";
  const auto in = choreograph("--style C --include " + six, dir + "/in");
  for (const auto& u : in["units"]) CHECK(six.find(std::string(u["tag"])) != std::string::npos);
  std::string log;
  CHECK(run_command(choreo_binary() + " choreograph '" + song() + "' -o " + dir + "/bad --exclude C-999-9", &log) != 0);
  CHECK(log.find("C-999-9") != std::string::npos);
  CHECK(!fs::exists(dir + "/bad/timeline.json"));
}
