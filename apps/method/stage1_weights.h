// The stage-1 weights format: a CAU predictor's parameters (safetensors, PyTorch names) with the
// vocabulary it predicts over and each unit's length in beats, all in one file. The only writer
// and the only reader of that format: `train-cau` saves through it, `dance` and the evaluations
// load through it.
//
// Metadata keys: "model" = "CAUPredictor", "options" (CAUPredictorOptions JSON), "vocabulary"
// (the V tags, comma-separated, SOD/EOD/NIL last), "unit_beats" (V integers, 0 for the special
// tokens), plus whatever the trainer adds (seed, epochs, losses, ...; train-cau writes "features",
// the audio front-end the model learned from: default or madmom, absent in older files = default).
#pragma once
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "apps/method/choreography.h"
#include "core/safetensors.h"
#include "nn/cau_predictor.h"

namespace choreo::method {

struct Stage1Model {
  std::unique_ptr<nn::CAUPredictor> model;
  Vocabulary vocab;
  std::vector<int> unit_beats;           // [V] beats of each unit (0: SOD, EOD, NIL)
  std::map<std::string, std::string> metadata;  // everything the file carries
};

// `unit_beats` maps CAU tags to beat counts (tags it does not name get 0). `extra` is merged into
// the metadata; the four keys above are always written by this function.
void save_stage1_model(const std::string& path, const nn::CAUPredictor& model, const Vocabulary& vocab,
                       const std::map<std::string, int>& unit_beats, std::map<std::string, std::string> extra = {});
// Throws "<path>: <problem>" for a file that is not a stage-1 model or whose parts disagree.
Stage1Model load_stage1_model(const std::string& path);
// The same from a file already read (errors name file.path).
Stage1Model stage1_model_from(const SafetensorsFile& file);

}  // namespace choreo::method
