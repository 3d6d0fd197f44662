// The madmom-compatible front-end: the .npy reader's validation, the manifest loader's, the input
// features' layout, deep chroma, and parity with madmom's stored DBN beats on its sample clip (real data and
// madmom's published weights from ../shared; both must be present).
#include <catch2/catch.hpp>

#include <algorithm>
#include <fstream>

#include "audio/decode.h"
#include "audio/madmom_beats.h"
#include "audio/madmom_chroma.h"
#include "audio/madmom_onsets.h"
#include "audio/times_io.h"
#include "core/npy.h"
#include "tests/support/shared_data.h"

using namespace choreo;
using namespace choreo::audio;

namespace {
std::string npy_bytes(const std::string& dict, const std::string& data) {
  std::string h = dict;
  while ((10 + h.size() + 1) % 64) h += ' ';
  h += '\n';
  std::string b = "\x93NUMPY";
  b += char(1), b += char(0), b += char(h.size() & 0xff), b += char(h.size() >> 8);
  return b + h + data;
}
std::string write(const std::string& dir, const std::string& name, const std::string& bytes) {
  const std::string p = dir + "/" + name;
  std::ofstream(p, std::ios::binary) << bytes;
  return p;
}
std::string floats(std::initializer_list<float> v) {
  std::string s;
  for (float f : v) s.append(reinterpret_cast<const char*>(&f), 4);
  return s;
}
std::string models_dir() { return choreo::test::shared_path("madmom_models"); }
}  // namespace

TEST_CASE("npy: reads float32 C-order arrays and refuses what it cannot read, naming the file") {
  const std::string d = choreo::test::make_temp_dir("npy");
  const std::string ok = write(d, "ok.npy", npy_bytes("{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3), }",
                                                      floats({1, 2, 3, 4, 5, 6.5f})));
  Tensor t = read_npy(ok);
  REQUIRE(t.shape() == Shape({2, 3}));
  CHECK(t.data()[5] == 6.5f);
  CHECK(read_npy(write(d, "v.npy", npy_bytes("{'descr': '<f4', 'fortran_order': False, 'shape': (1,), }",
                                             floats({-2}))))
            .data()[0] == -2.f);
  struct Bad {
    const char* name;
    std::string bytes, message;
  };
  const Bad bad[] = {
      {"magic.npy", "NUMPY not really", "bad magic"},
      {"int.npy", npy_bytes("{'descr': '<i8', 'fortran_order': False, 'shape': (1,), }", std::string(8, '\0')),
       "dtype '<i8'"},
      {"fortran.npy", npy_bytes("{'descr': '<f4', 'fortran_order': True, 'shape': (2, 3), }", floats({1, 2, 3, 4, 5, 6})),
       "Fortran"},
      {"short.npy", npy_bytes("{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3), }", floats({1, 2, 3})),
       "truncated"},
      {"nan.npy", npy_bytes("{'descr': '<f4', 'fortran_order': False, 'shape': (1,), }", floats({NAN})), "not finite"},
      {"header.npy", std::string("\x93NUMPY\x01\x00\xff\x00{'descr'", 17), "truncated .npy header"},
  };
  for (const Bad& b : bad) {
    const std::string p = write(d, b.name, b.bytes);
    INFO(b.name);
    CHECK_THROWS_WITH(read_npy(p), Catch::Contains(p) && Catch::Contains(b.message));
  }
  CHECK_THROWS_WITH(read_npy(d + "/absent.npy"), Catch::Contains("absent.npy"));
}

TEST_CASE("madmom: a models folder without a manifest is refused by name") {
  const std::string d = choreo::test::make_temp_dir("madmom_empty");
  CHECK_THROWS_WITH(MadmomBeatActivation(d), Catch::Contains(d) && Catch::Contains("manifest.json"));
  CHECK_THROWS_WITH(MadmomBeatActivation(d + "/nope"), Catch::Contains("no such folder"));
  write(d, "manifest.json", "{\"beats_blstm_1\": {\"layers\": []}}");
  CHECK_THROWS_WITH(MadmomBeatActivation(d), Catch::Contains("manifest.json") && Catch::Contains("no layers"));
}

TEST_CASE("madmom: beat input features are 266 values a frame, spectrogram then positive difference") {
  // A 440 Hz tone starting at 0.5 s: frames before it are silent, its onset shows in the differences.
  std::vector<float> x(44100, 0.f);
  for (size_t i = 22050; i < x.size(); ++i) x[i] = 0.5f * float(std::sin(2 * M_PI * 440 * double(i) / 44100));
  int T = 0;
  const std::vector<float> f = madmom_beat_input(x.data(), x.size(), 44100, &T);
  REQUIRE(T == 100);
  REQUIRE(f.size() == size_t(100) * kMadmomBeatInputs);
  double early = 0, onset_diff = 0, steady_diff = 0;
  for (int k = 0; k < kMadmomBeatInputs; ++k) {
    early += std::abs(f[size_t(20) * kMadmomBeatInputs + size_t(k)]);
    REQUIRE(f[size_t(60) * kMadmomBeatInputs + size_t(k)] >= 0.f);
  }
  for (int t = 40; t < 60; ++t)
    for (int k = 0; k < kMadmomBeatInputs; ++k) onset_diff += f[size_t(t) * kMadmomBeatInputs + size_t(k)];
  for (int t = 80; t < 100; ++t)
    for (int k = 0; k < kMadmomBeatInputs; ++k) steady_diff += f[size_t(t) * kMadmomBeatInputs + size_t(k)];
  CHECK(early == 0);
  CHECK(onset_diff > steady_diff);
}

TEST_CASE("madmom: the BLSTM ensemble + madmom's DBN reproduce madmom's stored beats on its sample clip "
          "(real data, madmom's weights)") {
  const MadmomBeatActivation act(models_dir());
  const Audio a = load_audio(choreo::test::shared_path("madmom_tests/sample.wav"));
  SpectrumCache cache(a.samples.data(), a.samples.size(), kAnalysisRate, 100);
  const std::vector<float> activation = act.compute(cache);
  REQUIRE(activation.size() == size_t(num_frames(a.samples.size(), kAnalysisRate, 100)));
  for (float v : activation) REQUIRE((v > 0.f && v < 1.f));
  const std::vector<double> beats = DbnBeatTracker(madmom_dbn_options()).track(activation);
  const auto madmom = read_times(choreo::test::shared_path("madmom_tests/sample.dbn_beat_tracker.txt"));
  std::string got;
  for (double b : beats) got += std::to_string(b) + " ";
  INFO("beats: " << got);
  REQUIRE(beats.size() == madmom.size());
  for (size_t i = 0; i < beats.size(); ++i) CHECK(beats[i] == Approx(madmom[i]).margin(1e-9));
}

TEST_CASE("madmom: the BRNN onset ensemble + OnsetDetector's peak picking reproduce madmom's stored onsets on "
          "its sample clip (real data, madmom's weights)") {
  const MadmomOnsetActivation act(models_dir());
  const Audio a = load_audio(choreo::test::shared_path("madmom_tests/sample.wav"));
  const std::vector<float> activation = act.compute(a.samples.data(), a.samples.size(), kAnalysisRate);
  REQUIRE(activation.size() == size_t(num_frames(a.samples.size(), kAnalysisRate, 100)));
  const std::vector<double> onsets = madmom_onset_peaks(activation);
  const auto madmom = read_times(choreo::test::shared_path("madmom_tests/sample.onset_detector.txt"));
  std::string got;
  for (double o : onsets) got += std::to_string(o) + " ";
  INFO("onsets: " << got);
  REQUIRE(onsets.size() == madmom.size());
  for (size_t i = 0; i < onsets.size(); ++i) CHECK(onsets[i] == Approx(madmom[i]).margin(1e-9));
}

TEST_CASE("madmom: deep chroma input is 15 centred frames of 105 bands, zeros beyond the song") {
  // 1 s of a 440 Hz tone: 10 frames at 10 fps.
  std::vector<float> x(44100);
  for (size_t i = 0; i < x.size(); ++i) x[i] = 0.5f * float(std::sin(2 * M_PI * 440 * double(i) / 44100));
  int T = 0;
  const std::vector<float> in = madmom_chroma_input(x.data(), x.size(), 44100, &T);
  REQUIRE(T == 10);
  constexpr size_t row = kDeepChromaContext * kDeepChromaBands;
  REQUIRE(in.size() == size_t(T) * row);
  auto slot = [&](int t, int c) { return &in[size_t(t) * row + size_t(c) * kDeepChromaBands]; };
  auto energy = [&](const float* b) {
    double s = 0;
    for (int k = 0; k < kDeepChromaBands; ++k) s += b[k];
    return s;
  };
  CHECK(energy(slot(0, 0)) == 0);       // frame -7: before the song
  CHECK(energy(slot(0, 7)) > 0);        // frame 0 itself
  CHECK(energy(slot(9, 14)) == 0);      // frame 16: after the song
  // Slot c of frame t is frame t + c - 7, whichever frame it is seen from.
  for (int k = 0; k < kDeepChromaBands; ++k) REQUIRE(slot(3, 9)[k] == slot(5, 7)[k]);
}

TEST_CASE("madmom: deep chroma names the notes of a synthetic chord (madmom's weights)") {
  // Piano-like tones (5 decaying harmonics) of a triad, 3 s; the mean chroma's three largest bins
  // must be the chord's pitch classes, in choreo's order (0 = C).
  const MadmomChroma dc(models_dir());
  auto triad = [](std::initializer_list<double> hz) {
    std::vector<float> x(3 * 44100, 0.f);
    for (size_t i = 0; i < x.size(); ++i)
      for (double f : hz)
        for (int h = 1; h <= 5; ++h)
          x[i] += 0.08f / float(h) * float(std::sin(2 * M_PI * f * h * double(i) / 44100));
    return x;
  };
  struct Chord {
    const char* name;
    std::vector<double> hz;
    std::vector<int> classes;
  };
  const Chord chords[] = {{"C major", {261.63, 329.63, 392.00}, {0, 4, 7}},
                          {"A minor", {220.00, 261.63, 329.63}, {9, 0, 4}},
                          {"F# major", {185.00, 233.08, 277.18}, {6, 10, 1}}};
  for (const Chord& c : chords) {
    const std::vector<float> x = triad({c.hz[0], c.hz[1], c.hz[2]});
    int T = 0;
    const std::vector<float> ch = dc.chroma(x.data(), x.size(), 44100, &T);
    REQUIRE(T == 30);
    double mean[12] = {};
    for (int t = 0; t < T; ++t)
      for (int p = 0; p < 12; ++p) {
        REQUIRE((ch[size_t(t) * 12 + size_t(p)] >= 0.f && ch[size_t(t) * 12 + size_t(p)] <= 1.f));
        mean[p] += ch[size_t(t) * 12 + size_t(p)] / T;
      }
    std::vector<int> order(12);
    for (int p = 0; p < 12; ++p) order[size_t(p)] = p;
    std::sort(order.begin(), order.end(), [&](int a, int b) { return mean[a] > mean[b]; });
    std::vector<int> top(order.begin(), order.begin() + 3), want = c.classes;
    std::sort(top.begin(), top.end());
    std::sort(want.begin(), want.end());
    std::string got;
    for (int p = 0; p < 12; ++p) got += std::to_string(mean[p]) + " ";
    INFO(c.name << ": mean chroma " << got);
    CHECK(top == want);
  }
}

TEST_CASE("madmom: a deep chroma network of the wrong shape is refused naming the manifest") {
  const std::string d = choreo::test::make_temp_dir("madmom_chroma_bad");
  write(d, "manifest.json",
        "{\"chroma_dnn\": {\"layers\": [{\"type\": \"FeedForwardLayer\", \"activation_fn\": \"tanh\"}, {}, {}, {}]}}");
  CHECK_THROWS_WITH(MadmomChroma(d), Catch::Contains("manifest.json") && Catch::Contains("relu FeedForwardLayer"));
  write(d, "manifest.json", "{\"chroma_dnn\": {\"layers\": [{}, {}]}}");
  CHECK_THROWS_WITH(MadmomChroma(d), Catch::Contains("fewer than 4"));
}
