// See weights_check.h.
#include "apps/method/weights_check.h"

#include <cmath>
#include <stdexcept>

#include "core/io.h"

namespace choreo::method {

std::string params_checksum(const nn::Module& m) {
  std::uint64_t h = kFnv1a64Start;
  for (const auto& [name, p] : m.named_parameters()) {
    // Weights are stored as F32 whatever the build's `real`, so hash the float values.
    for (index_t i = 0; i < p.numel(); ++i) {
      const float v = static_cast<float>(p.data()[i]);
      h = fnv1a64(&v, sizeof v, h);
    }
  }
  return hex64(h);
}

void check_parameter_count(const std::string& path, std::int64_t expected, const SafetensorsFile& file) {
  std::int64_t held = 0;
  for (const auto& [name, t] : file.tensors) held += t.numel();
  if (held != expected)
    throw std::runtime_error(path + ": the 'options' metadata describe a model of " + std::to_string(expected) +
                             " parameters, but the file holds " + std::to_string(held) + " values");
}

void check_loaded_params(const std::string& path, const nn::Module& m, const std::map<std::string, std::string>& metadata) {
  for (const auto& [name, p] : m.named_parameters())
    for (index_t i = 0; i < p.numel(); ++i)
      if (!std::isfinite(p.data()[i]))
        throw std::runtime_error(path + ": parameter " + name + " holds a non-finite value (damaged or diverged weights)");
  auto it = metadata.find(kParamsChecksumKey);
  if (it != metadata.end() && it->second != params_checksum(m))
    throw std::runtime_error(path + ": the parameters do not match their recorded checksum (the file is damaged)");
}

}  // namespace choreo::method
