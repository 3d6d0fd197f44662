// `choreo model-info` end to end: the totals it prints equal the networks' parameter counts, each
// plan and part is selectable, a bad option exits 2 and a checkpoint is described after validation.
#include <catch2/catch.hpp>

#include <filesystem>

#include "nn/cau_predictor.h"
#include "nn/checkpoint.h"
#include "nn/inpaint_net.h"
#include "tests/support/shared_data.h"

using namespace choreo;
using namespace choreo::nn;

namespace {
std::string with_commas(index_t n) {
  std::string s = std::to_string(n);
  for (int i = static_cast<int>(s.size()) - 3; i > 0; i -= 3) s.insert(static_cast<size_t>(i), ",");
  return s;
}
std::string model_info(const std::string& args, int* rc) {
  const std::string bin = test::choreo_binary();
  if (!std::filesystem::exists(bin)) FAIL("the choreo binary " << bin << " is not built (build the `choreo` target)");
  std::string out;
  *rc = test::run_command(bin + " model-info " + args, &out);
  return out;
}
}  // namespace

TEST_CASE("model-info: prints layers and totals equal to the networks' parameter counts", "[nn][cli]") {
  Generator gen(0);
  int rc = -1;
  std::string out = model_info("", &rc);
  CHECK(rc == 0);
  CAUPredictor cau(CAUPredictorOptions{}, gen);
  CHECK(out.find("total parameters: " + with_commas(cau.num_parameters())) != std::string::npos);
  CHECK(out.find("gru.") == std::string::npos);  // the GRU is one layer line, named "gru"
  CHECK(out.find("weight_ih_l0 [192, 192]") != std::string::npos);
  for (std::string part : {"joint", "root"}) {
    InpaintNet m(InpaintNetOptions::preset(part, "flat32"), gen);
    CHECK(out.find("total parameters: " + with_commas(m.num_parameters())) != std::string::npos);
  }
  out = model_info("--net inpaint --part root --unet-plan 32-64-128-256", &rc);
  CHECK(rc == 0);
  InpaintNet big(InpaintNetOptions::preset("root", "32-64-128-256"), gen);
  CHECK(out.find("total parameters: " + with_commas(big.num_parameters())) != std::string::npos);
  CHECK(out.find("unet.bottleneck.0") != std::string::npos);
  CHECK(out.find("CAUPredictor") == std::string::npos);
  model_info("--unet-plan 64", &rc);
  CHECK(rc == 2);
  model_info("--vocab 2", &rc);
  CHECK(rc == 2);

  const std::string dir = test::make_temp_dir("modelinfo");
  InpaintNetOptions o = InpaintNetOptions::preset("root");
  InpaintNet m(o, gen);
  save_checkpoint(dir + "/r.safetensors", m, nullptr, CheckpointInfo{m.type(), o.to_json(), 7, 3, 0, {}});
  out = model_info("--checkpoint " + dir + "/r.safetensors", &rc);
  CHECK(rc == 0);
  CHECK(out.find("step 7") != std::string::npos);
  CHECK(out.find("total parameters: " + with_commas(m.num_parameters())) != std::string::npos);
  out = model_info("--checkpoint " + dir + "/missing.safetensors", &rc);
  CHECK(rc == 1);
  CHECK(out.find("missing.safetensors: no such file") != std::string::npos);
  std::filesystem::remove_all(dir);
}
