// Inputs that are not regular files: a FIFO given as the song, the beats, a C3D or the weights
// would block the command forever, and a folder given as the weights was read as a huge file. Each
// is refused before it is opened, with a one-line error naming the path and saying what it is.
#include <catch2/catch.hpp>

#include <filesystem>
#include <string>
#include <sys/stat.h>

#include "tests/support/shared_data.h"

namespace fs = std::filesystem;
using namespace choreo::test;

namespace {
std::string q(const std::string& s) { return "'" + s + "'"; }
std::string song() { return source_dir() + "/assets/music/Kevin_MacLeod_-_Vibe_Ace.ogg"; }

// Runs `args` (under a time limit, so a command that blocks fails the test instead of hanging it):
// non-zero exit, the last line an error naming `path` and `what`, and no output at `out`.
void expect_refused(const std::string& args, const std::string& path, const std::string& what, const std::string& out) {
  std::string log;
  const int rc = run_command("timeout 30 " + choreo_binary() + " " + args, &log);
  INFO(args << "\n" << log);
  CHECK(rc != 0);
  CHECK(rc != 124);  // timeout's status: the command blocked
  while (!log.empty() && log.back() == '\n') log.pop_back();
  const std::string last = log.substr(log.rfind('\n') == std::string::npos ? 0 : log.rfind('\n') + 1);
  CHECK(last.find("error: " + path + ": " + what) != std::string::npos);
  CHECK(last.find("bad_alloc") == std::string::npos);
  CHECK_FALSE(fs::exists(out));
}
}  // namespace

TEST_CASE("inputs: a FIFO or a folder is refused before it is opened", "[inputs]") {
  const std::string dir = make_temp_dir("inputs"), fifo = dir + "/pipe", out = dir + "/out";
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  const std::string is_fifo = "is a FIFO (named pipe), not a regular file", is_folder = "is a folder, not a file";
  expect_refused("dance " + q(fifo) + " -o " + q(out), fifo, is_fifo, out);
  expect_refused("dance " + q(song()) + " --model " + q(fifo) + " -o " + q(out), fifo, is_fifo, out);
  expect_refused("dance " + q(song()) + " --model " + q(dir) + " -o " + q(out), dir, is_folder, out);
  expect_refused("dance " + q(song()) + " --transition inpaint --inpaint " + q(dir + "/x") + " -o " + q(out),
                 dir + "/x_joint.safetensors", "no such file", out);
  expect_refused("model-info --checkpoint " + q(fifo), fifo, is_fifo, out);
  expect_refused("model-info --checkpoint " + q(dir), dir, is_folder, out);
  expect_refused("mocap stitch --cau C-1-1 --beats " + q(fifo) + " -o " + q(out), fifo, is_fifo, out);
  expect_refused("mocap convert " + q(fifo) + " -o " + q(out), fifo, is_fifo, out);
  expect_refused("beats " + q(fifo) + " -o " + q(out), fifo, is_fifo, out);
}

TEST_CASE("errors: running out of memory is said in words, not as a bare std::bad_alloc", "[inputs]") {
  // A 40 MB address-space limit leaves room to start but not to analyse the song.
  const std::string out = make_temp_dir("nomem") + "/out";
  std::string log;
  const int rc = run_command("ulimit -v 40000; " + choreo_binary() + " dance " + q(song()) + " --threads 1 -o " + q(out), &log);
  INFO(log);
  REQUIRE(rc != 0);
  CHECK(log.find("error: out of memory") != std::string::npos);
  CHECK(log.find("error: std::bad_alloc") == std::string::npos);
  CHECK_FALSE(fs::exists(out));
}
