// The whole audio front-end for one song: 44.1 kHz mono in, every feature ChoreoNet reads out.
//
// Dims: T = ceil(n * 100 / 44100) frames at 100 fps; T10 = ceil(n * 10 / 44100) chroma frames.
// The model input is [T][14]: chroma (held: frame t uses chroma frame floor(t / 10); chroma.h's, or
// madmom's deep chroma), then the beat activation, then the onset activation (SuperFlux, or madmom's
// neural detector); the madmom networks come with --activations madmom.
#pragma once
#include <string>
#include <vector>

#include "audio/beat_activation.h"
#include "audio/chroma.h"
#include "audio/dbn_beats.h"
#include "audio/onsets.h"
#include "audio/tempo_estimate.h"

namespace choreo::audio {

class MadmomOnsetActivation;
class MadmomChroma;

constexpr int kFeatureFps = 100;
constexpr int kChromaFps = 10;
constexpr int kModelChannels = 14;

// Bumped whenever the front-end's output changes for the same audio (a tracker setting, a filter's
// summation order), so a feature cache written by an older build is recomputed, never reused.
inline constexpr int kFeaturePipelineVersion = 2;

// The tracker as the pipeline runs it: madmom's DBN with a stiffer tempo-change penalty (lambda =
// 400 against madmom's 100) plus a weak log-normal tempo prior (one octave wide, weight 0.3 per
// frame) centred on the song's own dominant tempo (tempo_estimate.h; 90 bpm if that is undefined).
// The weight-free activation needs both: the prior to pick the beat level on real music, the
// stiffer penalty to keep it (and the phase) through sections where the flux peaks on syncopations;
// docs/audio.md has the tables and the leave-one-out figure.
inline DbnBeatOptions pipeline_dbn_options() {
  DbnBeatOptions o;
  o.prior_bpm = 90.0;
  o.prior_octaves = 1.0;
  o.prior_weight = 0.3;
  o.transition_lambda = 400.0;
  return o;
}

struct FeatureOptions {
  SuperFluxOptions superflux;
  PeakPickOptions peaks;
  DbnBeatOptions dbn = pipeline_dbn_options();
  // Centre the tracker's tempo prior on the song's own dominant tempo (tempo_estimate.h) instead of
  // the fixed prior_bpm; the fixed centre is used for silent songs.
  bool centre_prior_on_song_tempo = true;
  GlobalTempoOptions global_tempo;
  ChromaOptions chroma;
  const BeatActivation* beat_activation = nullptr;  // nullptr: the weight-free default
  // madmom's neural onset detector (madmom_onsets.h) for the onset activation and the onsets;
  // nullptr: SuperFlux and its peak picking.
  const MadmomOnsetActivation* madmom_onsets = nullptr;
  // madmom's deep chroma extractor (madmom_chroma.h) for the chroma; nullptr: chroma.h's.
  const MadmomChroma* madmom_chroma = nullptr;
};

struct SongFeatures {
  double duration = 0;             // s
  int frames = 0;                  // T
  int chroma_frames = 0;           // T10
  std::vector<float> chroma;       // [T10][12], bin 0 = C
  std::vector<float> beat_act;     // [T] in [0, 1]
  std::vector<float> onset_act;    // [T] SuperFlux units (>= 0)
  std::vector<double> beats;       // s
  std::vector<double> onsets;      // s
  double tempo = 0;                // bpm, tempo_from_beats (0: fewer than 2 beats)
  std::string beat_activation_name;

  std::vector<float> model_input() const;  // [T][14]
};

// signal: [n] mono at kAnalysisRate (44.1 kHz).
SongFeatures extract_features(const std::vector<float>& signal, const FeatureOptions& opt = {});

// The names of the 14 model-input channels, in order.
const std::vector<std::string>& model_channel_names();

}  // namespace choreo::audio
