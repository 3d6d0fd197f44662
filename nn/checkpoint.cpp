// See checkpoint.h.
#include "nn/checkpoint.h"

#include <limits>
#include <stdexcept>

namespace choreo::nn {

namespace {

const std::string kModel = "model.", kOptim = "optim.", kExtra = "extra.";

std::uint64_t parse_u64(const SafetensorsFile& f, const std::string& key) {
  auto it = f.metadata.find(key);
  if (it == f.metadata.end()) throw std::runtime_error(f.path + ": checkpoint metadata lacks '" + key + "'");
  const std::string& s = it->second;
  if (s.empty() || s.size() > 20 || s.find_first_not_of("0123456789") != std::string::npos)
    throw std::runtime_error(f.path + ": checkpoint metadata '" + key + "' is not a non-negative integer: '" + s + "'");
  try {
    return std::stoull(s);
  } catch (const std::exception&) {
    throw std::runtime_error(f.path + ": checkpoint metadata '" + key + "' is out of range: '" + s + "'");
  }
}

}  // namespace

CheckpointInfo checkpoint_info(const SafetensorsFile& f) {
  auto get = [&](const std::string& k) -> const std::string& {
    auto it = f.metadata.find(k);
    if (it == f.metadata.end()) throw std::runtime_error(f.path + ": checkpoint metadata lacks '" + k + "'");
    return it->second;
  };
  if (f.metadata.count("format") == 0 || f.metadata.at("format") != kCheckpointFormat)
    throw std::runtime_error(f.path + ": not a choreo checkpoint (metadata format is not '" +
                             std::string(kCheckpointFormat) + "')");
  CheckpointInfo info;
  info.model_type = get("model_type");
  info.config_json = get("config");
  const std::uint64_t step = parse_u64(f, "step");
  if (step > static_cast<std::uint64_t>(std::numeric_limits<long>::max()))
    throw std::runtime_error(f.path + ": checkpoint metadata 'step' is out of range: '" + f.metadata.at("step") + "'");
  info.step = static_cast<long>(step);
  info.seed = parse_u64(f, "seed");
  info.rng_offset = parse_u64(f, "rng_offset");
  for (const auto& [k, v] : f.metadata)
    if (k.compare(0, kExtra.size(), kExtra) == 0) info.extra[k.substr(kExtra.size())] = v;
  for (const auto& [name, t] : f.tensors)
    if (name.compare(0, kExtra.size(), kExtra) == 0) info.tensors.emplace_back(name.substr(kExtra.size()), t);
  return info;
}

void save_checkpoint(const std::string& path, const Module& model, const Optimizer* opt, const CheckpointInfo& info,
                     const ReduceLROnPlateau* sched) {
  NamedTensors tensors = model.state_dict(kModel);
  std::map<std::string, std::string> meta{{"format", kCheckpointFormat},
                                          {"model_type", model.type()},
                                          {"config", info.config_json},
                                          {"step", std::to_string(info.step)},
                                          {"seed", std::to_string(info.seed)},
                                          {"rng_offset", std::to_string(info.rng_offset)}};
  if (info.step < 0) throw std::invalid_argument(path + ": negative step");
  if (opt) meta["optimizer"] = opt->export_state(kOptim, tensors);
  if (sched) meta["scheduler"] = sched->export_state();
  for (const auto& [k, v] : info.extra) meta[kExtra + k] = v;
  for (const auto& [name, t] : info.tensors) tensors.emplace_back(kExtra + name, t);
  save_safetensors(path, tensors, meta);
}

CheckpointInfo read_checkpoint_info(const std::string& path) { return checkpoint_info(load_safetensors(path)); }

CheckpointInfo load_checkpoint(const std::string& path, Module& model, Optimizer* opt, ReduceLROnPlateau* sched) {
  return load_checkpoint(load_safetensors(path), model, opt, sched);
}

CheckpointInfo load_checkpoint(const SafetensorsFile& f, Module& model, Optimizer* opt, ReduceLROnPlateau* sched) {
  const std::string& path = f.path;
  CheckpointInfo info = checkpoint_info(f);
  if (info.model_type != model.type())
    throw std::runtime_error(path + ": checkpoint holds a " + info.model_type + ", not a " + model.type());
  // Every tensor must belong to the model, the optimizer or the caller: nothing unexplained in the file.
  for (const auto& [name, t] : f.tensors)
    if (name.compare(0, kModel.size(), kModel) != 0 && name.compare(0, kOptim.size(), kOptim) != 0 &&
        name.compare(0, kExtra.size(), kExtra) != 0)
      throw std::runtime_error(path + ": " + name + ": unexpected tensor in a checkpoint");
  if (opt && f.metadata.count("optimizer") == 0)
    throw std::runtime_error(path + ": checkpoint has no optimizer state (weights only)");
  if (sched && f.metadata.count("scheduler") == 0)
    throw std::runtime_error(path + ": checkpoint has no scheduler state");
  // All-or-nothing across the parts: keep the current weights until the optimizer and scheduler
  // state have loaded too (each part validates fully before it changes anything).
  NamedTensors backup;
  for (const auto& [n, p] : model.named_parameters()) backup.emplace_back(n, p.detach());
  model.load_state_dict(f, kModel, /*strict=*/true);
  try {
    if (opt) opt->import_state(kOptim, f, f.metadata.at("optimizer"));
    if (sched) sched->import_state(f.metadata.at("scheduler"), path);
  } catch (...) {
    auto params = model.named_parameters();
    for (size_t i = 0; i < params.size(); ++i) params[i].second.copy_from(backup[i].second);
    throw;
  }
  return info;
}

}  // namespace choreo::nn
