// The dance tempo ranges (the prior a user's --style gives the beat tracker) and the MP3 gapless
// lead that puts madmom's reference beats, tracked on a plain decoding, onto choreo's timeline.
#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <map>

#include "audio/beat_eval.h"
#include "audio/decode.h"
#include "audio/features.h"
#include "audio/mp3_gapless.h"
#include "audio/style_tempo.h"
#include "audio/tempo_eval.h"
#include "audio/times_io.h"
#include "tests/support/shared_data.h"

using namespace choreo::audio;

namespace {

// The first frame of an MPEG-1 layer III stereo stream at 44.1 kHz carrying an Info tag whose
// encoder string is `encoder` and whose encoder delay is `delay`.
std::string info_frame(const std::string& encoder, int delay) {
  std::string f(417, '\0');
  f[0] = '\xFF', f[1] = '\xFB', f[2] = '\x90', f[3] = '\x00';  // MPEG-1 L3, 128 kb/s, 44.1 kHz, stereo
  const size_t x = 4 + 32;
  f.replace(x, 4, "Info");
  f[x + 7] = 0x0F;  // frames, bytes, TOC and quality present
  const size_t tag = x + 8 + 4 + 4 + 100 + 4;
  f.replace(tag, encoder.size(), encoder);
  f[tag + 21] = static_cast<char>(delay >> 4);
  f[tag + 22] = static_cast<char>((delay & 15) << 4);
  return f;
}

std::string write_temp(const std::string& name, const std::string& bytes) {
  const std::string path = choreo::test::make_temp_dir("gapless") + "/" + name;
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

}  // namespace

TEST_CASE("style tempo: every dance's range is narrower than an octave and holds its competition tempo", "[audio]") {
  // Competition tempi in bars per minute × beats per bar.
  const std::map<std::string, std::pair<double, double>> competition = {
      {"C", {30 * 4, 32 * 4}}, {"R", {25 * 4, 27 * 4}}, {"T", {31 * 4, 33 * 4}}, {"W", {28 * 3, 30 * 3}}};
  for (const auto& [style, bpm] : competition) {
    INFO(style);
    const TempoRange r = style_tempo_range(style);
    CHECK(r.max_bpm < 2 * r.min_bpm);  // one metrical level only
    CHECK(r.min_bpm <= bpm.first);
    CHECK(r.max_bpm >= bpm.second);
    DbnBeatOptions dbn;
    use_style_tempo(dbn, style);
    CHECK(dbn.min_bpm == r.min_bpm);
    CHECK(dbn.max_bpm == r.max_bpm);
  }
  CHECK_THROWS_WITH(style_tempo_range("X"), Catch::Contains("unknown dance style 'X'"));
  // No dance named: the union of the four.
  DbnBeatOptions any;
  use_style_tempo(any, "auto");
  CHECK(any.min_bpm == danceable_tempo_range().min_bpm);
  CHECK(any.max_bpm == danceable_tempo_range().max_bpm);
  for (const char* style : {"C", "R", "T", "W"}) {
    CHECK(danceable_tempo_range().min_bpm <= style_tempo_range(style).min_bpm);
    CHECK(danceable_tempo_range().max_bpm >= style_tempo_range(style).max_bpm);
  }
  CHECK(danceable_tempo_range().min_bpm == 60);
  CHECK(danceable_tempo_range().max_bpm == 150);
  DbnBeatOptions bad;
  CHECK_THROWS(use_style_tempo(bad, "waltz"));
}

TEST_CASE("style tempo: a waltz that madmom's tempo-change penalty doubles is tracked at the experts' level in the "
          "dances' range and with the pipeline's stiffer penalty (real data)", "[audio]") {
  // W/24: with madmom's lambda = 100 the tracker reads 172.9 bpm at 55-215 bpm, where the experts
  // count 87.2; no dance here is counted above 150. The pipeline's lambda = 400 keeps the level
  // even at 55-215 bpm.
  const std::string mp3 = choreo::test::shared_path("choreonet/music/W/24.mp3");
  const auto songs = read_grid_dances(choreo::test::shared_path("choreonet"));
  GridDance w24;
  for (const GridDance& d : songs)
    if (d.style == "W" && d.id == 24) w24 = d;
  REQUIRE(w24.bpm() > 0);
  const Audio a = load_audio(mp3);
  FeatureOptions madmom_penalty, dances, pipeline;
  REQUIRE(pipeline.dbn.transition_lambda == 400.0);
  madmom_penalty.dbn.transition_lambda = 100.0;
  dances.dbn.transition_lambda = 100.0;
  use_style_tempo(dances.dbn, "auto");
  auto tracked = [&](const FeatureOptions& o) {
    return tempo_in_span(extract_features(a.samples, o).beats, w24.start_s, w24.end_s);
  };
  const double plain_bpm = tracked(madmom_penalty), dance_bpm = tracked(dances), pipeline_bpm = tracked(pipeline);
  INFO("grid " << w24.bpm() << ", tracked with lambda 100: " << plain_bpm << " at 55-215 bpm, " << dance_bpm
               << " in the dances' range; with lambda 400 at 55-215 bpm: " << pipeline_bpm);
  CHECK(classify_tempo(plain_bpm, w24.bpm()) == TempoVerdict::double_tempo);
  CHECK(classify_tempo(dance_bpm, w24.bpm()) == TempoVerdict::match);
  CHECK(classify_tempo(pipeline_bpm, w24.bpm()) == TempoVerdict::match);
}

TEST_CASE("style tempo: the experts' grid of every dataset song that counts lies in its dance's range (real data)",
          "[audio]") {
  int checked = 0;
  for (const GridDance& d : read_grid_dances(choreo::test::shared_path("choreonet"))) {
    if (grid_contradicts_pulse(d.style, d.id) || d.bpm() <= 0) continue;
    INFO(d.style << "/" << d.id << " at " << d.bpm() << " bpm");
    const TempoRange r = style_tempo_range(d.style);
    CHECK(d.bpm() >= r.min_bpm);
    CHECK(d.bpm() <= r.max_bpm);
    checked++;
  }
  CHECK(checked >= 39);
}

TEST_CASE("mp3 gapless lead: Info frame + encoder delay + 529 when a gapless tag is present, else 0", "[audio]") {
  CHECK(mp3_plain_decoder_lead(write_temp("lame.mp3", info_frame("LAME3.99r", 576))) ==
        Approx((1152 + 576 + 529) / 44100.0));
  CHECK(mp3_plain_decoder_lead(write_temp("lavc.mp3", std::string("ID3\x03\x00\x00\x00\x00\x00\x05", 10) + std::string(5, 'x') +
                                                          info_frame("Lavc57.89", 1105))) ==
        Approx((1152 + 1105 + 529) / 44100.0));
  CHECK(mp3_plain_decoder_lead(write_temp("plain.mp3", info_frame("Nothing!!", 576))) == 0);  // no gapless tag
  std::string no_info = info_frame("LAME3.99r", 576);
  no_info.replace(36, 4, "abcd");
  CHECK(mp3_plain_decoder_lead(write_temp("noinfo.mp3", no_info)) == 0);
  CHECK(mp3_plain_decoder_lead(write_temp("x.wav", "RIFF....WAVEfmt ")) == 0);
  CHECK_THROWS_WITH(mp3_plain_decoder_lead("/nonexistent/a.mp3"), Catch::Contains("/nonexistent/a.mp3: cannot read"));
}

TEST_CASE("mp3 gapless lead: madmom's beats, moved onto choreo's decoding, line up with choreo's (real data)",
          "[audio]") {
  // C/5: LAME-encoded, tracked at the experts' level by both. Moved by the lead, madmom's beats sit
  // within a frame or two of ours; unmoved, they are 51 ms late.
  const std::string mp3 = choreo::test::shared_path("choreonet/music/C/5.mp3");
  const double lead = mp3_plain_decoder_lead(mp3);
  CHECK(lead == Approx(2257 / 44100.0));
  const SongFeatures f = extract_features(load_audio(mp3).samples);
  const std::vector<double> madmom = read_times(choreo::test::shared_path("choreonet/beats_madmom/C_5.beats"));
  auto median_offset = [&](double shift) {
    std::vector<double> d;
    for (double t : f.beats) {
      double best = 1e9;
      for (double m : madmom) best = std::abs(t - (m - shift)) < std::abs(best) ? t - (m - shift) : best;
      if (std::abs(best) < 0.12) d.push_back(best);
    }
    std::nth_element(d.begin(), d.begin() + static_cast<long>(d.size() / 2), d.end());
    return d[d.size() / 2];
  };
  INFO("median offset ours - madmom: " << median_offset(0) << " s unmoved, " << median_offset(lead) << " s moved");
  CHECK(std::abs(median_offset(lead)) <= 0.02);
  CHECK(median_offset(0) < -0.03);
  std::vector<double> moved;
  for (double t : madmom) moved.push_back(t - lead);
  CHECK(beat_f_measure(moved, f.beats) > beat_f_measure(madmom, f.beats));
}
