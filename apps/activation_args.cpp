// --activations / --madmom-models (see activation_args.h).
#include "apps/activation_args.h"

#include "audio/madmom_beats.h"

namespace choreo::cli {

void add_activation_options(Args& args) {
  args.option("--activations", "A",
              "activations: default (weight-free spectral flux beats, SuperFlux onsets) or madmom (madmom's\n"
              "BLSTM beat and BRNN onset ensembles and deep chroma network from --madmom-models, beats\n"
              "tracked with madmom's DBN settings)",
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
  r.chroma = std::make_unique<audio::MadmomChroma>(args.get("--madmom-models"));
  opt.madmom_onsets = r.onsets.get();
  opt.madmom_chroma = r.chroma.get();
  opt.dbn = audio::madmom_dbn_options();
  opt.centre_prior_on_song_tempo = false;
  return r;
}

method::FrontEnd stage1_front_end(const Args& args, LoadedActivations* loaded) {
  method::FrontEnd fe;
  *loaded = apply_activation_options(args, fe.options);
  fe.name = args.get("--activations");
  return fe;
}

void require_model_features(const std::string& model_path, const std::map<std::string, std::string>& metadata,
                            const method::FrontEnd& front_end) {
  const auto it = metadata.find("features");
  const std::string learned = it == metadata.end() ? "default" : it->second;
  if (learned == front_end.name) return;
  throw UsageError(model_path + " learned from " + learned + " features, not " + front_end.name + ": run with " +
                   (learned == "madmom" ? "--activations madmom --madmom-models DIR"
                                        : "the default activations (no --activations " + front_end.name + ")") +
                   ", or give a --model trained on " + front_end.name + " features");
}

}  // namespace choreo::cli
