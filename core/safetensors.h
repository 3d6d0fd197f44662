// safetensors files (https://github.com/huggingface/safetensors format): an 8-byte little-endian
// header length, a JSON header naming each tensor's dtype, shape and byte offsets (plus a
// "__metadata__" map of strings), then the raw little-endian data. Used for checkpoints, feature
// files and golden test values. Writes are atomic (temp file + rename); reads validate everything
// against the file size and throw std::runtime_error("<path>: <problem>") — never crash.
#pragma once
#include <cstddef>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "core/tensor.h"

namespace choreo {

struct SafetensorsFile {
  std::vector<std::pair<std::string, Tensor>> tensors;  // in file order
  std::map<std::string, std::string> metadata;
  const Tensor* find(const std::string& name) const;   // nullptr if absent
  const Tensor& at(const std::string& name) const;     // throws naming the file and tensor
  std::string path;
};

// Stores every tensor as F32 (converted from `real`), in the order given.
void save_safetensors(const std::string& path, const std::vector<std::pair<std::string, Tensor>>& tensors,
                      const std::map<std::string, std::string>& metadata = {});
// Reads F32 (and F64/F16/BF16, converted to `real`) tensors of up to 4 dims.
SafetensorsFile load_safetensors(const std::string& path);
// The same from bytes already in memory; `path` names them in errors and in SafetensorsFile::path.
SafetensorsFile parse_safetensors(const void* bytes, size_t size, const std::string& path);

}  // namespace choreo
