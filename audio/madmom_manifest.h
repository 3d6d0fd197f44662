// Reading madmom's published networks as converted to .npy files with a manifest.json that describes
// each network's layers (the layout of madmom_models/npy): shared by the beat, onset and chroma
// networks (madmom_beats.h, madmom_onsets.h, madmom_chroma.h).
#pragma once
#include <nlohmann/json.hpp>
#include <string>

#include "core/tensor.h"

namespace choreo::audio {

struct MadmomManifest {
  std::string dir;        // the folder holding manifest.json and the .npy files
  std::string path;       // dir/manifest.json, for messages
  nlohmann::json root;    // {network name: {"type": ..., "layers": [...]}}
};

// The folder holding manifest.json: `dir` itself or dir/npy (madmom_models' layout). Throws
// "<dir>: no manifest.json (...)" if neither has one.
std::string madmom_manifest_dir(const std::string& dir);

// Parses the manifest in `dir` (see madmom_manifest_dir); throws "<manifest>: <problem>".
MadmomManifest read_madmom_manifest(const std::string& dir);

// The layers of network `name`, at least `min_layers` of them; throws "<manifest>: ..." otherwise.
const nlohmann::json& madmom_network_layers(const MadmomManifest& m, const std::string& name, size_t min_layers);

// Reads the .npy an entry {"npy": FILE, "shape": [...]} names, checking it has `shape`; `what`
// names the array in messages.
Tensor load_madmom_array(const MadmomManifest& m, const nlohmann::json& entry, const std::string& what,
                         const Shape& shape);

}  // namespace choreo::audio
