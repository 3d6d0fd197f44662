// The beat-activation choice that `beats` and `features` share: --activations default|madmom and
// --madmom-models DIR (the user's own copy of madmom's published weights, converted to .npy with a
// manifest; see audio/madmom_beats.h).
#pragma once
#include <memory>

#include "apps/cli.h"
#include "audio/features.h"
#include "audio/madmom_onsets.h"

namespace choreo::cli {

void add_activation_options(Args& args);
// What --activations madmom loads; `opt` points into it, so it must outlive the extraction.
struct LoadedActivations {
  std::unique_ptr<audio::BeatActivation> beats;
  std::unique_ptr<audio::MadmomOnsetActivation> onsets;
};
// Applies the options to `opt`: with madmom, loads the beat and onset ensembles and switches the
// tracker to madmom's DBN settings (no tempo prior; range options given after this still apply).
// Loads nothing for the default activations.
LoadedActivations apply_activation_options(const Args& args, audio::FeatureOptions& opt);

}  // namespace choreo::cli
