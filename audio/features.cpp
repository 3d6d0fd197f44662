// One song's full feature extraction (see features.h).
#include "audio/features.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <ctime>

#include "audio/decode.h"
#include "audio/madmom_chroma.h"
#include "audio/madmom_onsets.h"

namespace choreo::audio {
namespace {

// CHOREO_AUDIO_TIMING=1 prints the CPU time of each step of one song on stderr (this thread's CPU
// time, so it is meaningful at any --jobs and on a loaded machine).
class StepTimer {
 public:
  StepTimer() : on_(std::getenv("CHOREO_AUDIO_TIMING") != nullptr), last_(now()) {}
  void step(const char* what) {
    if (!on_) return;
    const double t = now();
    std::fprintf(stderr, "audio timing: %-22s %7.3f s cpu\n", what, t - last_);
    last_ = t;
  }

 private:
  static double now() {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
  }
  bool on_;
  double last_;
};

}  // namespace

SongFeatures extract_features(const std::vector<float>& x, const FeatureOptions& opt) {
  StepTimer timer;
  SongFeatures f;
  f.duration = double(x.size()) / kAnalysisRate;
  f.frames = num_frames(x.size(), kAnalysisRate, kFeatureFps);
  SpectrumCache cache(x.data(), x.size(), kAnalysisRate, kFeatureFps);
  std::unique_ptr<BeatActivation> fallback;
  const BeatActivation* ba = opt.beat_activation;
  if (!ba) {
    fallback = default_beat_activation();
    ba = fallback.get();
  }
  if (opt.madmom_onsets) {
    ba->want(cache);
    f.onset_act = opt.madmom_onsets->compute(x.data(), x.size(), kAnalysisRate);
    f.onsets = madmom_onset_peaks(f.onset_act, kFeatureFps);
    timer.step("madmom onsets");
  } else {
    want_superflux(cache, opt.superflux);  // both activations' spectrograms from shared STFT passes
    ba->want(cache);
    f.onset_act = superflux_activation(cache, opt.superflux);  // runs the 2048-sample STFT pass
    timer.step("stft 2048 + superflux");
    f.onsets = pick_onsets(f.onset_act, kFeatureFps, opt.peaks);
  }
  f.beat_activation_name = ba->name();
  f.beat_act = ba->compute(cache);
  f.beat_act.resize(size_t(f.frames), 0.f);
  timer.step("beat activation");
  DbnBeatOptions dbn = opt.dbn;
  dbn.fps = kFeatureFps;
  if (opt.centre_prior_on_song_tempo && dbn.prior_bpm > 0) {
    GlobalTempoOptions g = opt.global_tempo;
    g.fps = kFeatureFps;
    g.min_bpm = dbn.min_bpm;
    g.max_bpm = dbn.max_bpm;
    const double song_bpm = estimate_global_tempo(f.beat_act, g);
    if (song_bpm > 0) dbn.prior_bpm = song_bpm;
  }
  f.beats = DbnBeatTracker(dbn).track(f.beat_act);
  f.tempo = tempo_from_beats(f.beats);
  timer.step("dbn beat tracking");
  if (opt.madmom_chroma) {
    f.chroma = opt.madmom_chroma->chroma(x.data(), x.size(), kAnalysisRate, &f.chroma_frames);
    timer.step("madmom deep chroma");
  } else {
    ChromaOptions co = opt.chroma;
    co.fps = kChromaFps;
    f.chroma = chroma(x, kAnalysisRate, co, &f.chroma_frames);
    timer.step("chroma");
  }
  return f;
}

std::vector<float> SongFeatures::model_input() const {
  std::vector<float> m(size_t(frames) * kModelChannels, 0.f);  // [T][14]
  for (int t = 0; t < frames; ++t) {
    float* row = &m[size_t(t) * kModelChannels];
    if (chroma_frames > 0) {
      const int c = std::min(chroma_frames - 1, t * kChromaFps / kFeatureFps);
      std::copy_n(&chroma[size_t(c) * 12], 12, row);
    }
    row[12] = beat_act[size_t(t)];
    row[13] = onset_act[size_t(t)];
  }
  return m;
}

const std::vector<std::string>& model_channel_names() {
  static const std::vector<std::string> names{"chroma_C", "chroma_C#", "chroma_D", "chroma_D#", "chroma_E",
                                              "chroma_F", "chroma_F#", "chroma_G", "chroma_G#", "chroma_A",
                                              "chroma_A#", "chroma_B", "beat_activation", "onset_activation"};
  return names;
}

}  // namespace choreo::audio
