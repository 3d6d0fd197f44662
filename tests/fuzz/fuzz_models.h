// Shared by the fuzz targets and their seeds: the small module the checkpoint target loads into,
// and the song key of the feature cache entries.
#pragma once
#include "nn/module.h"

namespace choreo::fuzz {

struct TinyModule : nn::Module {
  TinyModule() : Module("TinyModule") {
    weight = register_parameter("weight", Tensor::full({3, 2}, 0.5));
    bias = register_parameter("bias", Tensor::zeros({3}));
  }
  Tensor weight, bias;
};

// The song key the feature cache target asks for (shaped like song_cache_key's).
constexpr const char* kCacheKey = "/music/song.wav|1234|5678";
}  // namespace choreo::fuzz
