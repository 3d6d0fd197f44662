// The beat-activation choice that `beats` and `features` share: --activations default|madmom and
// --madmom-models DIR (the user's own copy of madmom's published weights, converted to .npy with a
// manifest; see audio/madmom_beats.h).
#pragma once
#include <memory>

#include "apps/cli.h"
#include "apps/method/song_features.h"
#include "audio/features.h"
#include "audio/madmom_chroma.h"
#include "audio/madmom_onsets.h"

namespace choreo::cli {

void add_activation_options(Args& args);
// What --activations madmom loads; `opt` points into it, so it must outlive the extraction.
struct LoadedActivations {
  std::unique_ptr<audio::BeatActivation> beats;
  std::unique_ptr<audio::MadmomOnsetActivation> onsets;
  std::unique_ptr<audio::MadmomChroma> chroma;
};
// Applies the options to `opt`: with madmom, loads the beat and onset ensembles and the deep chroma
// network, and switches the tracker to madmom's DBN settings (no tempo prior; range options given
// after this still apply).
// Loads nothing for the default activations.
LoadedActivations apply_activation_options(const Args& args, audio::FeatureOptions& opt);

// The stage-1 commands' front-end from the same options: "default", or "madmom" with its networks
// loaded into `loaded` (which must outlive the returned options' use).
method::FrontEnd stage1_front_end(const Args& args, LoadedActivations* loaded);

// A stage-1 model learned from one front-end's features (its "features" metadata; "default" when
// absent) and is fed only those: any other front-end is refused, naming the model file and the
// options that would match.
void require_model_features(const std::string& model_path, const std::map<std::string, std::string>& metadata,
                            const method::FrontEnd& front_end);

}  // namespace choreo::cli
