// `choreo eval-inpaint` end to end on held-out capture 19, at a small budget: every figure of both
// methods is reported (nets whose output is zero must score as linear blending), the feature
// extractor trains identically at 1 and 2 threads, the beat alignment of a `choreo dance` output
// sits beside its control, and nets or features that trained on the evaluated capture are refused.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "apps/method/stage2_weights.h"
#include "core/io.h"
#include "tests/support/shared_data.h"

using namespace choreo;
using namespace choreo::test;

namespace {

// A stage-2 pair for the 21-joint skeleton whose every parameter is zero (output: the blend).
void save_zero_nets(const std::string& prefix, const std::string& val_capture) {
  Generator gen(1);
  method::InpaintModels m;
  for (const char* part : {"joint", "root"}) {
    nn::InpaintNetOptions o = nn::InpaintNetOptions::preset(part, "flat32");
    o.params = std::string(part) == "joint" ? 80 : 7;
    auto net = std::make_unique<nn::InpaintNet>(o, gen);
    for (auto& [name, t] : net->named_parameters()) std::fill_n(t.data(), t.numel(), real(0));
    (std::string(part) == "joint" ? m.joint : m.root) = std::move(net);
  }
  method::save_inpaint_models(m, prefix, {{"val_capture", val_capture}});
}

std::string eval_cmd(const std::string& args) {
  return choreo_binary() + " eval-inpaint --data " + shared_path("choreonet") + " " + args;
}

}  // namespace

TEST_CASE("eval-inpaint: both methods on held-out capture 19, every figure, deterministic features (real data)", "[eval-inpaint]") {
  const std::string capture = shared_path("choreonet/raw_c3d/19.c3d");
  const std::string dir = make_temp_dir("eval-inpaint");
  save_zero_nets(dir + "/zero", "19");
  REQUIRE(run_command(choreo_binary() + " dance '" + source_dir() + "/assets/music/Kevin_MacLeod_-_Vibe_Ace.ogg' -o " + dir + "/dance") == 0);
  std::string log;
  const std::string common = capture + " --inpaint " + dir + "/zero --feature-steps 40 --max-windows 12 --max-dances 1";
  int rc = run_command(eval_cmd(common + " --features " + dir + "/f2.safetensors --threads 2 --dance " + dir + "/dance --json " + dir + "/r2.json"), &log);
  INFO(log);
  REQUIRE(rc == 0);
  REQUIRE(run_command(eval_cmd(common + " --features " + dir + "/f1.safetensors --threads 1 --json " + dir + "/r1.json")) == 0);
  const auto r = nlohmann::json::parse(read_file(dir + "/r2.json"));
  const auto r1 = nlohmann::json::parse(read_file(dir + "/r1.json"));
  CHECK(r["ground_truth_gaps"] == r1["ground_truth_gaps"]);  // the extractor trained at 1 and 2 threads alike
  CHECK(r["real_transitions"] == r1["real_transitions"]);
  CHECK(r["protocol"]["features_train_mse"] == r1["protocol"]["features_train_mse"]);

  const auto& g = r["ground_truth_gaps"];
  CHECK(g["windows"] == 12);
  for (const char* m : {"linear", "inpaint"}) {
    const std::string k(m);
    CHECK(g[k + "_joint_deg"].get<double>() > 1);   // 0.8 s of dance is not a straight line
    CHECK(g[k + "_joint_deg"].get<double>() < 40);
    CHECK(g[k + "_root_mm"].get<double>() > 1);
    CHECK(g[k + "_heading_deg"].get<double>() >= 0);
    CHECK(g[k + "_foot_skate_cm_s"].get<double>() > 0);  // on the truth's contacts, at any speed
    CHECK(g[k + "_foot_skate_own_contact_cm_s"].get<double>() > 0);
    CHECK(g[k + "_foot_skate_own_contact_cm_s"].get<double>() <= 50);  // own contacts: below the 500 mm/s limit
    CHECK(g[k + "_jerk_m_s3"].get<double>() > 0);
    CHECK(g[k + "_fid"].get<double>() >= 0);
    CHECK(std::isfinite(g[k + "_fid"].get<double>()));
  }
  // Zero nets leave the blend: the net column equals the linear one.
  CHECK(g["inpaint_joint_deg"].get<double>() == Approx(g["linear_joint_deg"].get<double>()).epsilon(1e-3));
  CHECK(g["inpaint_root_mm"].get<double>() == Approx(g["linear_root_mm"].get<double>()).epsilon(1e-3));
  CHECK(g["truth_fid"].get<double>() >= 0);
  CHECK(g.contains("truth_foot_skate_cm_s"));
  CHECK(g["truth_foot_contact_steps"].get<int>() > 0);
  CHECK(!g.contains("truth_joint_deg"));

  const auto& t = r["real_transitions"];
  CHECK(t["dances"] == 1);
  CHECK(t["transitions"].get<int>() > 5);
  CHECK(t["reference_segments"].get<int>() > 100);
  for (const char* key : {"linear_fid", "inpaint_fid", "linear_foot_skate_cm_s", "inpaint_jerk_m_s3"}) CHECK(t.contains(key));
  CHECK(!t.contains("linear_joint_deg"));  // no truth there

  const auto& dt = r["dance_transitions"];  // the dance's own transitions, both methods
  CHECK(dt["transitions"].get<int>() >= 1);
  CHECK(dt["inpaint_fid"].get<double>() == Approx(dt["linear_fid"].get<double>()).epsilon(1e-2).margin(1e-2));
  CHECK(dt["linear_jerk_m_s3"].get<double>() > 0);

  const auto& b = r["beat_alignment"];
  CHECK(b["dance_bas"].get<double>() > 0);
  CHECK(b["dance_bas"].get<double>() <= 1);
  CHECK(b["shifted_grid_bas"].get<double>() >= 0);
  CHECK(b["shift_s"].get<double>() > 0.1);  // half a beat
  CHECK(b["chance_bas"].get<double>() > 0.05);  // sigma 0.05 s against beats about 0.5 s apart
  CHECK(b["chance_bas"].get<double>() < 0.6);
  CHECK(b["music_beats"].get<int>() > 8);

  // At another window the nets run on W + 128 frames and say so.
  REQUIRE(run_command(eval_cmd(capture + " --inpaint " + dir + "/zero --features " + dir + "/f1.safetensors --window 16" +
                               " --max-windows 4 --max-dances -1 --json " + dir + "/w16.json")) == 0);
  const auto w = nlohmann::json::parse(read_file(dir + "/w16.json"));
  CHECK(w["protocol"]["window_frames"] == 144);
  CHECK(w["protocol"]["inpaint_note"].get<std::string>().find("64-frame gap") != std::string::npos);
  CHECK(w["ground_truth_gaps"]["linear_joint_deg"].get<double>() < g["linear_joint_deg"].get<double>());  // shorter gaps, smaller error
  CHECK(!w.contains("real_transitions"));
}

TEST_CASE("eval-inpaint: refuses what has trained on the evaluated capture, and bad input (real data)", "[eval-inpaint]") {
  const std::string capture = shared_path("choreonet/raw_c3d/19.c3d");
  const std::string dir = make_temp_dir("eval-inpaint-bad");
  std::string log;
  CHECK(run_command(eval_cmd(dir + "/missing.c3d"), &log) != 0);
  CHECK(log.find("missing.c3d: no such file") != std::string::npos);
  save_zero_nets(dir + "/other", "5");
  CHECK(run_command(eval_cmd(capture + " --inpaint " + dir + "/other --features " + dir + "/f.safetensors"), &log) != 0);
  CHECK(log.find("has trained on 19") != std::string::npos);
  CHECK(run_command(eval_cmd(capture + " --window 48"), &log) != 0);
  CHECK(log.find("--window must be") != std::string::npos);
  // Features trained with capture 5 held out have seen 19.
  REQUIRE(run_command(eval_cmd(shared_path("choreonet/raw_c3d/6.c3d") + " --features " + dir + "/f6.safetensors --feature-steps 5" +
                               " --max-windows 1 --max-dances -1"), &log) == 0);
  CHECK(run_command(eval_cmd(capture + " --features " + dir + "/f6.safetensors --max-dances -1"), &log) != 0);
  CHECK(log.find("trained on capture 19") != std::string::npos);
  CHECK(!std::filesystem::exists(dir + "/f.safetensors"));  // nothing written by a refused run
}
