// Real recordings: madmom's annotated sample clip and one dataset song. Kept short for CI (the full
// 47-song table is `choreo eval-tempo`, see docs/audio.md).
#include <catch2/catch.hpp>

#include "audio/beat_eval.h"
#include "audio/decode.h"
#include "audio/features.h"
#include "audio/tempo_eval.h"
#include "audio/times_io.h"
#include "tests/support/shared_data.h"

using namespace choreo::audio;

TEST_CASE("onsets: SuperFlux on madmom's sample clip vs the human onsets (real data)") {
  const Audio a = load_audio(choreo::test::shared_path("madmom_tests/sample.wav"));
  const SongFeatures f = extract_features(a.samples);
  const auto human = read_times(choreo::test::shared_path("madmom_tests/sample.onsets"));
  const auto madmom = read_times(choreo::test::shared_path("madmom_tests/sample.super_flux.txt"));
  const PRF ours = evaluate_onsets(human, f.onsets), theirs = evaluate_onsets(human, madmom);
  INFO("ours F " << ours.f_measure << " (" << f.onsets.size() << " onsets), madmom's SuperFlux F " << theirs.f_measure);
  CHECK(ours.f_measure >= 0.8);
  CHECK(ours.f_measure >= theirs.f_measure - 0.1);
}

TEST_CASE("beats: tempo of the sample clip (real data)") {
  // With madmom's settings (no tempo prior) our DBN on the flux activation must reproduce madmom's
  // own DBN beats on this clip (175 bpm, the double of the annotated 87.5, as sample.tempo allows).
  const Audio a = load_audio(choreo::test::shared_path("madmom_tests/sample.wav"));
  SpectrumCache cache(a.samples.data(), a.samples.size(), kAnalysisRate, kFeatureFps);
  const std::vector<float> act = default_beat_activation()->compute(cache);
  const std::vector<double> beats = DbnBeatTracker(DbnBeatOptions{}).track(act);
  const auto madmom = read_times(choreo::test::shared_path("madmom_tests/sample.dbn_beat_tracker.txt"));
  const auto human = read_times(choreo::test::shared_path("madmom_tests/sample.beats"));
  INFO("tempo " << tempo_from_beats(beats) << ", " << beats.size() << " beats");
  CHECK(tempo_from_beats(beats) == Approx(175.0).epsilon(0.04));
  CHECK(beat_f_measure(madmom, beats) >= 0.95);
  CHECK(evaluate_beats(human, beats).aml_t >= 0.75);  // the double level of the human beats
}

TEST_CASE("beats: a waltz matches its annotated grid tempo (real data)") {
  const std::string dir = choreo::test::shared_data_dir() + "/choreonet";
  GridDance w15;
  for (const GridDance& d : read_grid_dances(dir))
    if (d.style == "W" && d.id == 15) w15 = d;
  REQUIRE(w15.id == 15);
  const Audio a = load_audio(choreo::test::shared_path("choreonet/music/W/15.mp3"));
  const SongFeatures f = extract_features(a.samples);
  const double tracked = tempo_in_span(f.beats, w15.start_s, w15.end_s);
  INFO("grid " << w15.bpm() << " bpm, tracked " << tracked << " bpm");
  CHECK(classify_tempo(tracked, w15.bpm()) == TempoVerdict::match);
}
