// --activations / --madmom-models (see activation_args.h).
#include "apps/activation_args.h"

#include "audio/madmom_beats.h"

namespace choreo::cli {

void add_activation_options(Args& args) {
  args.option("--activations", "A",
              "activations: default (weight-free spectral flux beats, SuperFlux onsets) or madmom (madmom's\n"
              "BLSTM beat and BRNN onset ensembles from --madmom-models, beats tracked with madmom's DBN\n"
              "settings; chroma stays choreo's)",
              "default")
      .option("--madmom-models", "DIR", "madmom's published networks as .npy + manifest.json (DIR or DIR/npy)");
}

LoadedActivations apply_activation_options(const Args& args, audio::FeatureOptions& opt) {
  const std::string a = args.get("--activations");
  if (a == "default") {
    if (args.has("--madmom-models")) throw UsageError("--madmom-models needs --activations madmom");
    return {};
  }
  if (a != "madmom") throw UsageError("--activations must be default or madmom, not '" + a + "'");
  if (!args.has("--madmom-models")) throw UsageError("--activations madmom needs --madmom-models DIR");
  LoadedActivations r;
  r.beats = std::make_unique<audio::MadmomBeatActivation>(args.get("--madmom-models"));
  r.onsets = std::make_unique<audio::MadmomOnsetActivation>(args.get("--madmom-models"));
  opt.beat_activation = r.beats.get();
  opt.madmom_onsets = r.onsets.get();
  opt.dbn = audio::madmom_dbn_options();
  opt.centre_prior_on_song_tempo = false;
  return r;
}

}  // namespace choreo::cli
