// PyTorch loads choreo's checkpoints: this test writes a checkpoint of each network (with optimizer
// state after one step) plus an input and choreo's output, then runs tools/check_torch_load.py
// (Debian's /usr/bin/python3 with python3-torch), which rebuilds the modules in torch, loads the
// weights with strict=True and compares the outputs to 1e-4. Missing python3-torch fails the test.
#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/autograd.h"
#include "core/ops.h"
#include "nn/cau_predictor.h"
#include "nn/checkpoint.h"
#include "nn/inpaint_net.h"
#include "tests/support/shared_data.h"

using namespace choreo;
using namespace choreo::nn;

namespace {

Tensor ids_tensor(const std::vector<int>& ids, const Shape& s) {
  std::vector<real> v(ids.begin(), ids.end());
  return Tensor::from(s, v);
}


}  // namespace

TEST_CASE("torch: PyTorch loads choreo checkpoints strict and reproduces choreo's outputs", "[torch][checkpoint]") {
  const std::string dir = test::make_temp_dir("torchload");
  nlohmann::json cases = nlohmann::json::array();

  {  // CAUPredictor, default architecture.
    Generator gen(31);
    CAUPredictor m(CAUPredictorOptions{}, gen);
    RMSprop opt(m.named_parameters(), RMSpropOptions{1e-3});
    const index_t B = 1, T = 2;
    Tensor x = Tensor::empty({B, T, 14, 1000});
    fill_normal(x, 0, 1, gen);
    std::vector<int> y = {164, 17};
    Tensor loss = nll_loss(reshape(m.forward(x, y), {B * T, 167}), {17, 3});
    loss.backward();
    opt.step();
    save_checkpoint(dir + "/cau.safetensors", m, &opt, CheckpointInfo{m.type(), m.options.to_json(), 1, 31, gen.offset(), {}});
    m.eval();
    NoGradGuard ng;
    Tensor out = m.forward(x, y);
    Tensor enc = m.encode(reshape(slice(x, 0, 0, 1), {T, 14, 1000}));
    Tensor mt = reshape(slice(enc, 0, 1, 2), {1, 64});
    Tensor h0 = Tensor::empty({1, 1, 64});
    fill_uniform(h0, -0.5f, 0.5f, gen);
    auto [lp, h] = m.step(mt, {42}, h0);
    save_safetensors(dir + "/cau_io.safetensors", {{"x", x}, {"y_prev", ids_tensor(y, {B, T})}, {"out", out}, {"enc", enc},
                                                   {"m_t", mt}, {"step_y", ids_tensor({42}, {1})}, {"h0", h0},
                                                   {"step_logp", lp}, {"step_h", h}});
    cases.push_back({{"name", "cau"}, {"checkpoint", "cau.safetensors"}, {"io", "cau_io.safetensors"}});
  }
  for (auto [part, plan] : {std::pair<std::string, std::string>{"joint", "flat32"}, {"root", "32-64-128-256"}}) {
    Generator gen(32);
    InpaintNetOptions o = InpaintNetOptions::preset(part, plan);
    InpaintNet m(o, gen);
    Adam opt(m.named_parameters(), AdamOptions{});
    // One Adam step from synthetic gradients (no backward: this test is about loading, and the
    // sanitizer build is slow), so the checkpoint carries optimizer state next to the weights.
    for (auto& [n, p] : m.named_parameters()) {
      Tensor g = Tensor::empty(p.shape());
      fill_normal(g, 0, 1e-2f, gen);
      std::copy(g.data(), g.data() + g.numel(), p.grad());
    }
    opt.step();
    Tensor x = Tensor::empty({1, 192, o.params});
    fill_normal(x, 0, 1, gen);
    const std::string name = "inpaint_" + part + "_" + plan;
    save_checkpoint(dir + "/" + name + ".safetensors", m, &opt, CheckpointInfo{m.type(), o.to_json(), 1, 32, gen.offset(), {}});
    NoGradGuard ng;
    Tensor out = m.forward(x);
    save_safetensors(dir + "/" + name + "_io.safetensors", {{"x", x}, {"out", out}});
    cases.push_back({{"name", name}, {"checkpoint", name + ".safetensors"}, {"io", name + "_io.safetensors"}});
  }
  {
    std::ofstream mf(dir + "/manifest.json");
    mf << nlohmann::json{{"cases", cases}, {"tol", 1e-4}}.dump(1);
  }
  REQUIRE(std::filesystem::exists("/usr/bin/python3"));  // Debian's interpreter, where python3-torch lives
  std::string output;
  const int rc = test::run_command("/usr/bin/python3 " + test::source_dir() + "/tools/check_torch_load.py " + dir, &output);
  INFO("check_torch_load.py said:\n" << output);
  if (rc == 3) FAIL("python3-torch is missing for /usr/bin/python3: run scripts/setup.sh\n" << output);
  CHECK(rc == 0);
  CHECK(output.find("ok cau") != std::string::npos);
  CHECK(output.find("ok inpaint_joint_flat32") != std::string::npos);
  CHECK(output.find("ok inpaint_root_32-64-128-256") != std::string::npos);
  std::filesystem::remove_all(dir);
}
