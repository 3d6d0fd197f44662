// See stage2_weights.h.
#include "apps/method/stage2_weights.h"

#include <cmath>
#include <cstdlib>
#include <stdexcept>

#include "core/rng.h"
#include "apps/method/weights_check.h"
#include "core/io.h"
#include "core/safetensors.h"
#include "apps/method/root_ridge.h"

namespace choreo::method {

void save_inpaint_models(const InpaintModels& models, const std::string& prefix,
                         const std::map<std::string, std::string>& metadata) {
  const nn::Module& root = models.root_ridge ? static_cast<const nn::Module&>(*models.root_ridge) : *models.root;
  auto meta_j = metadata, meta_r = metadata;
  meta_j["part"] = "joint";
  meta_j["options"] = models.joint->options.to_json();
  meta_r["part"] = "root";
  if (models.root_ridge) {
    meta_j["root_model"] = meta_r["root_model"] = "ridge";  // a Linear((G + 2C)·7, (G + 1)·7): root_ridge.h
  } else {
    meta_j["root_model"] = meta_r["root_model"] = "unet";
    meta_r["options"] = models.root->options.to_json();
  }
  meta_j["gap_input"] = meta_r["gap_input"] = models.gap_input;
  meta_j["residual_sigma"] = meta_r["residual_sigma"] = exact_text(models.residual_sigma);
  meta_j[kParamsChecksumKey] = meta_r["joint_" + std::string(kParamsChecksumKey)] = params_checksum(*models.joint);
  meta_r[kParamsChecksumKey] = meta_j["root_" + std::string(kParamsChecksumKey)] = params_checksum(root);
  // Each file names its partner's checksum: a run killed between the two writes, or files from
  // two runs, are caught as a mismatched pair when loaded.
  models.joint->save(prefix + "_joint.safetensors", meta_j);
  root.save(prefix + "_root.safetensors", meta_r);
}

namespace {

// The closed-form root model from its file: a Linear whose shape names its gap.
std::shared_ptr<nn::Linear> root_ridge_from(const SafetensorsFile& f) {
  const Tensor& w = f.at("weight");
  const Tensor& b = f.at("bias");
  if (w.dim() != 2 || b.dim() != 1 || b.size(0) != w.size(0) || f.tensors.size() != 2)
    throw std::runtime_error(f.path + ": a ridge root model holds weight [O, I] and bias [O] only");
  Generator gen(0);
  auto lin = std::make_shared<nn::Linear>(nn::LinearOptions(w.size(1), w.size(0)), gen);
  try {
    root_ridge_gap(*lin);
  } catch (const std::exception& e) {
    throw std::runtime_error(f.path + ": " + e.what());
  }
  lin->load_state_dict(f);
  check_loaded_params(f.path, *lin, f.metadata);
  return lin;
}

}  // namespace

std::unique_ptr<nn::InpaintNet> inpaint_net_from(const SafetensorsFile& f) {
  auto it = f.metadata.find("options");
  if (it == f.metadata.end()) throw std::runtime_error(f.path + ": no 'options' metadata (not an inpainting model)");
  nn::InpaintNetOptions o;
  try {
    o = nn::InpaintNetOptions::from_json(it->second);
  } catch (const std::exception& e) {
    throw std::runtime_error(f.path + ": bad 'options' metadata: " + e.what());
  }
  check_parameter_count(f.path, o.parameter_count(), f);
  Generator gen(0);
  auto net = std::make_unique<nn::InpaintNet>(o, gen);
  net->load_state_dict(f);
  check_loaded_params(f.path, *net, f.metadata);
  return net;
}

InpaintModels load_inpaint_models(const std::string& prefix) {
  InpaintModels models;
  std::map<std::string, std::string> joint_meta;
  for (const char* part : {"joint", "root"}) {
    const std::string path = prefix + "_" + part + ".safetensors";
    require_regular_file(path);  // a folder reads as a huge size, a FIFO blocks
    SafetensorsFile f = load_safetensors(path);
    auto rm = f.metadata.find("root_model");
    // Files written before the root could be a ridge fit hold no key: a U-Net.
    if (std::string(part) == "root" && rm != f.metadata.end() && rm->second != "unet") {
      if (rm->second != "ridge")
        throw std::runtime_error(path + ": bad 'root_model' metadata '" + rm->second + "' (unet or ridge)");
      models.root_ridge = root_ridge_from(f);
      continue;
    }
    auto net = inpaint_net_from(f);
    if (std::string(part) == "joint") {
      joint_meta = f.metadata;
      // Files written before the nets could see the blend hold no key: they saw a zeroed gap.
      auto gi = f.metadata.find("gap_input");
      if (gi != f.metadata.end()) {
        if (gi->second != "zeroed" && gi->second != "blend")
          throw std::runtime_error(path + ": bad 'gap_input' metadata '" + gi->second + "' (zeroed or blend)");
        models.gap_input = gi->second;
      }
      // Files written before the residual could be smoothed hold no key: it was not.
      auto rs = f.metadata.find("residual_sigma");
      if (rs != f.metadata.end()) {
        char* end = nullptr;
        const double v = std::strtod(rs->second.c_str(), &end);
        if (rs->second.empty() || *end || !std::isfinite(v) || v < 0 || v > 32)
          throw std::runtime_error(path + ": bad 'residual_sigma' metadata '" + rs->second + "' (0 to 32 frames)");
        models.residual_sigma = v;
      }
    }
    (std::string(part) == "joint" ? models.joint : models.root) = std::move(net);
  }
  // The pair must come from one save (files written before pairs were recorded are accepted).
  auto partner = joint_meta.find("root_" + std::string(kParamsChecksumKey));
  const nn::Module& root = models.root_ridge ? static_cast<const nn::Module&>(*models.root_ridge) : *models.root;
  if (partner != joint_meta.end() && partner->second != params_checksum(root))
    throw std::runtime_error(prefix + "_root.safetensors: not the partner of " + prefix +
                             "_joint.safetensors (the two files come from different saves)");
  return models;
}

}  // namespace choreo::method
