// Weights files whose metadata is malformed — options that are not JSON, a field of the wrong type
// or an absurd size, a beat count that is not a number — are refused with an error that names the
// file and says the problem in words, never the JSON library's raw text or a bare "stoi".
#include <catch2/catch.hpp>

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "apps/method/stage1_weights.h"
#include "apps/method/stage2_weights.h"
#include "core/rng.h"
#include "core/safetensors.h"
#include "tests/support/shared_data.h"
#include "tests/support/error_of.h"

using namespace choreo;
using namespace choreo::method;
using choreo::test::error_of;

namespace {


// Rewrites the metadata entry `key` of the safetensors file at `path`.
void set_metadata(const std::string& path, const std::string& key, const std::string& value) {
  SafetensorsFile f = load_safetensors(path);
  f.metadata[key] = value;
  save_safetensors(path, f.tensors, f.metadata);
}

// The option values each loader must refuse, and a word its message must hold.
const std::pair<std::string, std::string> kBadOptions[] = {
    {"not json", "not valid JSON"},
    {"[1, 2]", "not an object"},
    {"{}", "is missing"},
};

void check_words(const std::string& e, const std::string& path, const std::string& expect) {
  INFO(e);
  CHECK(e.rfind(path + ": ", 0) == 0);
  CHECK(e.find(expect) != std::string::npos);
  CHECK(e.find("json.exception") == std::string::npos);
}

}  // namespace

TEST_CASE("stage-1 weights: malformed metadata is refused in words, naming the file", "[method][weights]") {
  const Vocabulary v = Vocabulary::from_tags({"T-1-1", "T-2-1"});
  nn::CAUPredictorOptions o;
  o.window = 64;
  o.enc_channels = {4, 4};
  o.m_dim = o.emb_dim = o.hidden = 8;
  o.vocab = v.size();
  Generator gen(1);
  nn::CAUPredictor model(o, gen);
  const std::string path = test::make_temp_dir("weights") + "/cau.safetensors";
  save_stage1_model(path, model, v, {{"T-1-1", 4}});
  const std::string good = load_safetensors(path).metadata.at("options");
  CHECK_NOTHROW(load_stage1_model(path));

  auto with_field = [&](const std::string& key, const std::string& value) {
    nlohmann::json j = nlohmann::json::parse(good);
    j[key] = nlohmann::json::parse(value);
    return j.dump();
  };
  const std::pair<std::string, std::string> cases[] = {
      kBadOptions[0], kBadOptions[1], kBadOptions[2],
      {with_field("hidden", "\"8\""), "hidden is a string"},
      {with_field("hidden", "1e12"), "hidden is a number with a fraction"},
      {with_field("hidden", "1000000000000"), "hidden is 1000000000000, out of range"},
      {with_field("enc_channels", "[4, \"4\"]"), "enc_channels[1] is a string"},
      {with_field("enc_channels", "4"), "enc_channels is an integer"},
      {with_field("decoder", "3"), "decoder is an integer"},
  };
  for (const auto& [options, expect] : cases) {
    set_metadata(path, "options", options);
    check_words(error_of([&] { load_stage1_model(path); }), path, expect);
  }
  set_metadata(path, "options", good);
  for (const char* beats : {"4,x,0,0,0", "4,99999999999,0,0,0", "4,,0,0,0"}) {
    set_metadata(path, "unit_beats", beats);
    check_words(error_of([&] { load_stage1_model(path); }), path, "not a beat count");
  }
}

TEST_CASE("stage-2 weights: malformed options metadata is refused in words, naming the file", "[method][weights]") {
  Generator gen(1);
  InpaintModels m;
  for (const char* part : {"joint", "root"}) {
    nn::InpaintNetOptions o = nn::InpaintNetOptions::preset(part, "flat32");
    o.params = std::string(part) == "joint" ? 8 : 7;
    (std::string(part) == "joint" ? m.joint : m.root) = std::make_unique<nn::InpaintNet>(o, gen);
  }
  const std::string prefix = test::make_temp_dir("weights") + "/inpaint", path = prefix + "_root.safetensors";
  save_inpaint_models(m, prefix, {});
  const std::string good = load_safetensors(path).metadata.at("options");
  CHECK_NOTHROW(load_inpaint_models(prefix));
  nlohmann::json j = nlohmann::json::parse(good);
  j["frames"] = "64";
  const std::pair<std::string, std::string> cases[] = {
      kBadOptions[0], kBadOptions[1], kBadOptions[2], {j.dump(), "frames is a string"}};
  for (const auto& [options, expect] : cases) {
    set_metadata(path, "options", options);
    check_words(error_of([&] { load_inpaint_models(prefix); }), path, expect);
  }
}
