// A song's stage-1 input (the 14-channel 100 fps matrix, beats, tempo), computed by the audio
// front-end and optionally cached on disk as safetensors (keyed by the file's path, size and mtime
// and the front-end's version, so a changed file or a changed front-end is recomputed).
#pragma once
#include <string>
#include <vector>

#include "apps/method/stage1.h"
#include "audio/features.h"

namespace choreo::method {

struct SongInput {
  std::string path;
  MusicMatrix music;
  std::vector<double> beats;  // s
  double tempo = 0;           // bpm
  double duration = 0;        // s
};

// Which audio front-end computes the stage-1 input: the weight-free default, or madmom's networks
// (`--activations madmom`; apps/activation_args.h). The name keys the feature cache and is recorded
// in the stage-1 weights ("features"), so a model is only ever fed the features it learned from.
struct FrontEnd {
  std::string name = "default";   // "default" or "madmom"
  audio::FeatureOptions options;  // its network pointers are owned by the caller
};

// cache_dir empty: no cache. `style` tracks the beats within a dance's tempo range
// (audio/style_tempo.h): C, R, T or W as a user who names the dance asks, auto for any of the four;
// empty: the tracker's own 55–215 bpm.
SongInput analyse_song(const std::string& path, const std::string& cache_dir = "", const std::string& style = "",
                       const FrontEnd& front_end = {});

}  // namespace choreo::method
