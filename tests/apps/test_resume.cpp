// Killed training runs: `train-cau` and `train-inpaint` are killed with SIGKILL right after their
// first checkpoint, resumed with `--resume` alone, and must end with exactly the bytes of a run
// never stopped — at 1 and at 2 threads (real data, tiny budgets).
#include <catch2/catch.hpp>

#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <thread>

#include "core/io.h"
#include "core/safetensors.h"
#include "tests/support/shared_data.h"

using namespace choreo::test;
using choreo::load_safetensors;
using choreo::SafetensorsFile;
namespace fs = std::filesystem;

namespace {

bool exists(const std::string& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0;
}

// Starts `cmd` (stdout/stderr to `log`), waits until `checkpoint` appears, kills the run with
// SIGKILL and reaps it. Returns false if the run ended on its own first.
bool kill_after_checkpoint(const std::string& cmd, const std::string& checkpoint, const std::string& log) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::execl("/bin/sh", "sh", "-c", ("exec " + cmd + " >" + log + " 2>&1").c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  REQUIRE(pid > 0);
  int status = 0;
  for (;;) {
    if (exists(checkpoint)) break;
    if (::waitpid(pid, &status, WNOHANG) == pid) return false;  // finished (or failed) before any checkpoint
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ::kill(pid, SIGKILL);
  ::waitpid(pid, &status, 0);
  return WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL;
}

std::string bytes(const std::string& path) { return choreo::read_file(path); }

}  // namespace

TEST_CASE("train-cau: a run killed with SIGKILL and resumed ends with the bytes of an unbroken run (real data)",
          "[resume]") {
  const std::string data = shared_path("choreonet");
  const std::string dir = make_temp_dir("resume-cau");
  // The feature cache is shared with the other tests that read the corpus (it is keyed by content).
  const std::string base = choreo_binary() + " train-cau --data " + data + " --cache feature-cache --epochs 2" +
                           " --dropout 0.3 --transpose --patience 5 --checkpoint-every 3";
  std::string out;
  REQUIRE(run_command(base + " --threads 1 -o " + dir + "/whole.st --log " + dir + "/whole.log", &out) == 0);
  INFO(out);
  CHECK_FALSE(exists(dir + "/whole.st.ckpt"));  // removed once the weights are written
  for (const char* threads : {"1", "2"}) {
    {
      INFO("killed and resumed at " << threads << " thread(s)");
      const std::string w = dir + "/killed" + threads + ".st", ckpt = w + ".ckpt";
      REQUIRE(kill_after_checkpoint(base + " --threads " + threads + " -o " + w + " --log " + w + ".log", ckpt,
                                    dir + "/killed.out"));
      REQUIRE_FALSE(exists(w));  // killed part-way: no weights yet
      std::string log;
      const int rc = run_command(choreo_binary() + " train-cau --resume " + ckpt + " --threads " + threads, &log);
      INFO(log);
      REQUIRE(rc == 0);
      CHECK(log.find("resuming " + ckpt + " at step ") != std::string::npos);
      CHECK(bytes(w) == bytes(dir + "/whole.st"));
      CHECK(bytes(w + ".log") == bytes(dir + "/whole.log"));  // lines written after the checkpoint are not doubled
      CHECK_FALSE(exists(ckpt));
    }
  }
}

TEST_CASE("train-inpaint: the pair killed with SIGKILL and resumed ends with the bytes of an unbroken run (real data)",
          "[resume]") {
  // Two captures and no validation capture keep the run short (the held-out scores are not what is tested).
  const std::string dir = make_temp_dir("resume-inpaint");
  fs::create_directories(dir + "/data/raw_c3d");
  for (const char* c : {"5", "19"})  // both train
    fs::create_symlink(shared_path(std::string("choreonet/raw_c3d/") + c + ".c3d"), dir + "/data/raw_c3d/" + c + ".c3d");
  // Every recipe option that carries state from step to step: the plateau schedule (patience 0, so
  // the rate may halve at any evaluation), the curve log, mirroring and both extra losses.
  const std::string base = choreo_binary() + " train-inpaint --data " + dir + "/data --val none --steps 6 --batch 2" +
                           " --checkpoint-every 2 --init he --zero-init --loss-region gap --path-weight 1 --foot-weight 1" +
                           " --mirror --schedule plateau --patience 0 --eval-every 1";
  std::string out;
  REQUIRE(run_command(base + " --threads 1 -o " + dir + "/whole --log " + dir + "/whole.log", &out) == 0);
  INFO(out);
  {  // The recipe travels with the weights.
    const SafetensorsFile joint = load_safetensors(dir + "/whole_joint.safetensors");
    const SafetensorsFile root = load_safetensors(dir + "/whole_root.safetensors");
    for (const auto& [key, value] : std::map<std::string, std::string>{{"loss_region", "gap"}, {"path_weight", "1"},
                                                                        {"foot_weight", "1"}, {"mirror", "1"},
                                                                        {"init", "he"}, {"zero_init", "1"},
                                                                        {"schedule", "plateau"}, {"root_model", "unet"}}) {
      INFO(key);
      CHECK(joint.metadata.at(key) == value);
      CHECK(root.metadata.at(key) == value);
    }
  }
  for (const char* threads : {"1", "2"}) {
    {
      INFO("killed and resumed at " << threads << " thread(s)");
      const std::string prefix = dir + "/killed" + threads, ckpt = prefix + ".ckpt";
      REQUIRE(kill_after_checkpoint(base + " --threads " + threads + " -o " + prefix + " --log " + prefix + ".log", ckpt,
                                    dir + "/killed.out"));
      REQUIRE_FALSE(exists(prefix + "_joint.safetensors"));
      std::string log;
      const int rc = run_command(choreo_binary() + " train-inpaint --resume " + ckpt + " --threads " + threads, &log);
      INFO(log);
      REQUIRE(rc == 0);
      CHECK(bytes(prefix + "_joint.safetensors") == bytes(dir + "/whole_joint.safetensors"));
      CHECK(bytes(prefix + "_root.safetensors") == bytes(dir + "/whole_root.safetensors"));
      CHECK(bytes(prefix + ".log") == bytes(dir + "/whole.log"));
      CHECK_FALSE(exists(ckpt));
    }
  }
  {  // A resume takes its configuration from the checkpoint and refuses what does not match.
    const std::string prefix = dir + "/other", ckpt = prefix + ".ckpt";
    REQUIRE(kill_after_checkpoint(base + " -o " + prefix, ckpt, dir + "/killed.out"));
    std::string log;
    // Other options beside --resume: a usage error, nothing run.
    CHECK(run_command(choreo_binary() + " train-inpaint --resume " + ckpt + " --steps 9", &log) == 2);
    CHECK(log.find("only --threads may be given") != std::string::npos);
    // Another command's checkpoint.
    CHECK(run_command(choreo_binary() + " train-cau --resume " + ckpt, &log) == 1);
    CHECK(log.find(ckpt + ": a checkpoint of `choreo train-inpaint`") != std::string::npos);
    // Other training captures than the run's: refused, not silently different.
    fs::remove(dir + "/data/raw_c3d/5.c3d");
    fs::create_symlink(shared_path("choreonet/raw_c3d/6.c3d"), dir + "/data/raw_c3d/6.c3d");
    CHECK(run_command(choreo_binary() + " train-inpaint --resume " + ckpt, &log) == 1);
    CHECK(log.find(ckpt + ": the training captures differ") != std::string::npos);
    CHECK_FALSE(exists(prefix + "_joint.safetensors"));
  }
}
