// Integrity of saved weights, shared by both weights formats: a checksum of every parameter's
// bytes (in the module's parameter order) recorded in the metadata at save and verified at load,
// and a refusal of any non-finite parameter, so damaged or diverged weights never reach a dance.
#pragma once
#include <cstdint>
#include <map>
#include <string>

#include "core/safetensors.h"
#include "nn/module.h"

namespace choreo::method {

constexpr const char* kParamsChecksumKey = "params_fnv1a64";

std::string params_checksum(const nn::Module& m);
// Throws "<path>: <problem>": a non-finite parameter (named), or a checksum that does not match
// the metadata's (files written before checksums were recorded are accepted without one).
// Before a model is built from a file's options: throws "<path>: <problem>" unless the file's
// tensors hold exactly the `expected` values the options describe (a tiny file whose options
// describe a huge model is refused without allocating it).
void check_parameter_count(const std::string& path, std::int64_t expected, const SafetensorsFile& file);
void check_loaded_params(const std::string& path, const nn::Module& m, const std::map<std::string, std::string>& metadata);

}  // namespace choreo::method
