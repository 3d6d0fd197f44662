// Accuracy on synthetic audio with exactly known beats and onsets: kicks on the beats, hi-hats on
// the off-beats, 60-200 bpm, swing, tempo drift, noise and a chord pad. Beat F >= 0.95 (+-70 ms) and
// onset F >= 0.95 (+-50 ms), choreo's accuracy bar.
#include <catch2/catch.hpp>

#include "audio/beat_eval.h"
#include "audio/features.h"
#include "tests/audio/synth.h"

using namespace choreo::audio;
using choreo::test::SynthSpec;

namespace {
void check_song(const SynthSpec& spec, const char* what) {
  const auto s = choreo::test::synthesize(spec);
  const SongFeatures f = extract_features(s.x);
  const double beat_f = beat_f_measure(s.beats, f.beats);
  const PRF onset = evaluate_onsets(s.onsets, f.onsets);
  INFO(what << ": bpm " << spec.bpm << (spec.end_bpm > 0 ? "->" + std::to_string(spec.end_bpm) : "") << ", tracked tempo "
            << f.tempo << ", beats " << f.beats.size() << "/" << s.beats.size() << ", onsets " << f.onsets.size() << "/"
            << s.onsets.size());
  CHECK(beat_f >= 0.95);
  CHECK(onset.f_measure >= 0.95);
}
}  // namespace

TEST_CASE("accuracy: kick clicks alone, 60-200 bpm") {
  for (double bpm : {60.0, 66.0, 90.0, 133.0, 175.0, 200.0}) {
    SynthSpec s;
    s.bpm = bpm;
    s.seconds = 20;
    s.offbeats = false;
    check_song(s, "kicks");
  }
}

TEST_CASE("accuracy: kicks with off-beat hats, 75-200 bpm") {
  // (At 60 bpm, eighth-note hats make 120 bpm the stronger pulse for this tracker: see docs/audio.md.)
  for (double bpm : {75.0, 90.0, 110.0, 128.0, 150.0, 175.0, 200.0}) {
    SynthSpec s;
    s.bpm = bpm;
    s.seconds = 20;
    check_song(s, "kicks + hats");
  }
}

TEST_CASE("accuracy: swing, drift, noise and a chord pad") {
  SynthSpec swing;
  swing.bpm = 100;
  swing.swing = 2.0 / 3.0;
  check_song(swing, "swing");
  SynthSpec drift;
  drift.bpm = 96;
  drift.end_bpm = 120;
  drift.seconds = 30;
  check_song(drift, "drift");
  SynthSpec slow_drift;
  slow_drift.bpm = 140;
  slow_drift.end_bpm = 120;
  slow_drift.seconds = 30;
  check_song(slow_drift, "drift down");
  SynthSpec noisy;
  noisy.bpm = 120;
  noisy.noise = 0.02;
  noisy.pad = {60, 64, 67};
  check_song(noisy, "noise + pad");
  SynthSpec kicks;
  kicks.bpm = 85;
  kicks.offbeats = false;
  kicks.pad = {57, 60, 64};
  check_song(kicks, "kicks only + pad");
}

TEST_CASE("accuracy: the tracked tempo of a steady synthetic track is within 1 %") {
  for (double bpm : {78.0, 123.0, 181.0}) {
    SynthSpec s;
    s.bpm = bpm;
    s.seconds = 20;
    const auto x = choreo::test::synthesize(s);
    const SongFeatures f = extract_features(x.x);
    INFO("bpm " << bpm << " tracked " << f.tempo);
    CHECK(f.tempo == Approx(bpm).epsilon(0.01));
  }
}

TEST_CASE("features: model input is [T][14], chroma held at 10 fps, activations in range") {
  SynthSpec s;
  s.seconds = 3.005;
  s.pad = {60, 64, 67};
  const auto x = choreo::test::synthesize(s);
  const SongFeatures f = extract_features(x.x);
  CHECK(f.frames == int((x.x.size() + 440) / 441));
  CHECK(f.chroma_frames == int((x.x.size() + 4409) / 4410));
  const std::vector<float> m = f.model_input();
  REQUIRE(m.size() == size_t(f.frames) * 14);
  for (int t = 0; t < f.frames; ++t) {
    const int c = std::min(f.chroma_frames - 1, t / 10);
    for (int k = 0; k < 12; ++k) REQUIRE(m[size_t(t) * 14 + size_t(k)] == f.chroma[size_t(c) * 12 + size_t(k)]);
    REQUIRE(m[size_t(t) * 14 + 12] == f.beat_act[size_t(t)]);
    REQUIRE(m[size_t(t) * 14 + 13] == f.onset_act[size_t(t)]);
    REQUIRE((f.beat_act[size_t(t)] >= 0.f && f.beat_act[size_t(t)] <= 1.f));
    REQUIRE(f.onset_act[size_t(t)] >= 0.f);
  }
  CHECK(model_channel_names().size() == 14);
  CHECK(model_channel_names()[0] == "chroma_C");
}
