// The stage-2 weights format: the two inpainting sub-models (joint rotations, root) as a pair of
// safetensors files <prefix>_joint.safetensors and <prefix>_root.safetensors (PyTorch names), each
// with its InpaintNetOptions JSON ("options") and its part ("joint" or "root") in the metadata.
// The only writer and reader of that format: `train-inpaint` saves through it, `dance` loads.
#pragma once
#include <map>
#include <memory>
#include <string>

#include "apps/method/stage2.h"
#include "core/safetensors.h"

namespace choreo::method {

void save_inpaint_models(const InpaintModels& models, const std::string& prefix,
                         const std::map<std::string, std::string>& metadata);
// Throws "<path>: <problem>" for a missing file or one that is not an inpainting model.
InpaintModels load_inpaint_models(const std::string& prefix);
// One sub-model of the pair from a file already read: its options, parameters and checksum
// checked (errors name file.path).
std::unique_ptr<nn::InpaintNet> inpaint_net_from(const SafetensorsFile& file);

}  // namespace choreo::method
