// The DBN tracker on hand-made activations: state space size, beats on impulses, tempo changes,
// thresholding (silence gives no beats); the global tempo estimate that centres its prior.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include "audio/dbn_beats.h"
#include "audio/tempo_estimate.h"

using namespace choreo::audio;

TEST_CASE("dbn: madmom's state space for 55-215 bpm at 100 fps") {
  DbnBeatOptions o;
  const DbnBeatTracker t(o);
  CHECK(t.num_intervals() == 82);  // 28 .. 109 frames
  CHECK(t.num_states() == (28 + 109) * 82 / 2);
}

TEST_CASE("dbn: beats land on activation impulses, including a tempo change") {
  std::vector<float> act(3000, 0.02f);
  std::vector<double> truth;
  int t = 40;
  for (; t < 1500; t += 50) truth.push_back(t / 100.0);  // 120 bpm
  for (; t < 2950; t += 44) truth.push_back(t / 100.0);  // 136 bpm
  for (double b : truth) {
    const int i = int(std::lround(b * 100));
    act[size_t(i)] = 1.0f;
    act[size_t(i - 1)] = act[size_t(i + 1)] = 0.5f;
  }
  const std::vector<double> beats = DbnBeatTracker().track(act);
  REQUIRE(beats.size() == truth.size());
  for (size_t i = 0; i < beats.size(); ++i) CHECK(beats[i] == Approx(truth[i]).margin(1e-9));
}

TEST_CASE("dbn: an activation below the threshold everywhere gives no beats") {
  CHECK(DbnBeatTracker().track(std::vector<float>(100000, 0.f)).empty());
  CHECK(DbnBeatTracker().track({}).empty());
  CHECK(DbnBeatTracker().track({1.f}).empty());
}

TEST_CASE("dbn: the tempo prior picks the beat level when the activation is ambiguous") {
  // Equal impulses every 35 frames (171 bpm) with accents every 70: without a prior the tracker
  // follows every impulse; a prior at 90 bpm settles on the accented level (85.7 bpm).
  std::vector<float> act(3000, 0.01f);
  for (int t = 20; t < 2990; t += 35) act[size_t(t)] = (t - 20) % 70 == 0 ? 0.9f : 0.6f;
  DbnBeatOptions plain;
  DbnBeatOptions prior;
  prior.prior_bpm = 90;
  CHECK(tempo_from_beats(DbnBeatTracker(plain).track(act)) == Approx(6000.0 / 35).epsilon(0.01));
  CHECK(tempo_from_beats(DbnBeatTracker(prior).track(act)) == Approx(6000.0 / 70).epsilon(0.01));
}

TEST_CASE("dbn: tempo from beats resolves below one frame and ignores a dropped beat") {
  std::vector<double> b;
  for (int i = 0; i < 40; ++i) b.push_back(std::round(i * 42.55) / 100.0);  // 141 bpm on 10 ms frames
  CHECK(tempo_from_beats(b) == Approx(141.0).epsilon(0.005));
  b.erase(b.begin() + 20);
  CHECK(tempo_from_beats(b) == Approx(141.0).epsilon(0.005));
  CHECK(tempo_from_beats({1.0}) == 0.0);
}

namespace {
// [frames] impulses of height `beat` every `period` frames, plus `off` half-way between them.
std::vector<float> pulse_train(int frames, int period, float beat, float off) {
  std::vector<float> a(static_cast<size_t>(frames), 0.f);
  for (int t = 0; t < frames; t += period) {
    a[size_t(t)] = beat;
    if (t + period / 2 < frames) a[size_t(t + period / 2)] = std::max(a[size_t(t + period / 2)], off);
  }
  return a;
}
}  // namespace

TEST_CASE("tempo estimate: the beat level of kicks with weaker off-beats, 70-120 bpm") {
  // (Faster strictly periodic trains come out at half tempo: the half-period credit then matches
  // the beat itself. The tracker's prior is one octave wide, so its observation model still puts
  // every kick on a beat there: the synthetic accuracy tests up to 200 bpm cover that.)
  for (int period : {50, 60, 70, 86}) {  // 120 .. 69.8 bpm
    const double bpm = estimate_global_tempo(pulse_train(6000, period, 1.f, 0.5f));
    INFO("period " << period << " frames, estimate " << bpm << " bpm");
    CHECK(bpm == Approx(6000.0 / period).epsilon(0.001));
  }
}

TEST_CASE("tempo estimate: silence and too-short activations give 0") {
  CHECK(estimate_global_tempo(std::vector<float>(5000, 0.f)) == 0.0);
  CHECK(estimate_global_tempo(std::vector<float>(50, 1.f)) == 0.0);
  CHECK(estimate_global_tempo({}) == 0.0);
}
