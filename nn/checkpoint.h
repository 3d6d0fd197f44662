// Training checkpoints: one safetensors file holding the model's parameters ("model.<name>"), the
// optimizer's state ("optim.<name>.<buffer>") and metadata — format tag, model type, the model's
// config JSON, training step, RNG seed and offset, optimizer and scheduler state JSON, plus any
// caller extras (strings in the metadata, tensors as "extra.<name>"). Written atomically (save_safetensors); loading validates the format tag, the model
// type, every tensor name and shape, and the optimizer state, with "<path>: <problem>" errors and
// nothing changed on failure of the model part. A PyTorch module loads the "model." tensors with
// strict=True after stripping the prefix (tools/check_torch_load.py does exactly that).
#pragma once
#include <cstdint>
#include <map>
#include <string>

#include "core/optim.h"
#include "core/rng.h"
#include "core/safetensors.h"
#include "nn/module.h"

namespace choreo::nn {

struct CheckpointInfo {
  std::string model_type;   // Module::type(), e.g. "CAUPredictor"
  std::string config_json;  // the model's options (to rebuild it before loading)
  long step = 0;            // optimizer steps taken
  std::uint64_t seed = 0, rng_offset = 0;  // the training Generator's state
  std::map<std::string, std::string> extra;  // anything else the caller wants kept
  NamedTensors tensors;                       // extra tensors the caller keeps, stored as "extra.<name>"
};

constexpr const char* kCheckpointFormat = "choreo-checkpoint-1";

// opt and sched may be null (a weights-only checkpoint).
void save_checkpoint(const std::string& path, const Module& model, const Optimizer* opt, const CheckpointInfo& info,
                     const ReduceLROnPlateau* sched = nullptr);
// Reads only the metadata (to build the right model from config_json first).
CheckpointInfo read_checkpoint_info(const std::string& path);
// Loads the parameters (strict) and, if given, the optimizer / scheduler state; returns the info.
CheckpointInfo load_checkpoint(const std::string& path, Module& model, Optimizer* opt = nullptr,
                               ReduceLROnPlateau* sched = nullptr);
// The same two from a checkpoint already read (load_safetensors or parse_safetensors).
CheckpointInfo checkpoint_info(const SafetensorsFile& file);
CheckpointInfo load_checkpoint(const SafetensorsFile& file, Module& model, Optimizer* opt = nullptr,
                               ReduceLROnPlateau* sched = nullptr);

}  // namespace choreo::nn
