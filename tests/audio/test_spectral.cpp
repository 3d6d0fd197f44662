// STFT framing and magnitudes, the FFT against a plain DFT, the logarithmic filterbank, and chroma
// on a synthetic chord pad.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <numeric>

#include "audio/chroma.h"
#include "audio/fft.h"
#include "audio/filterbank.h"
#include "audio/stft.h"
#include "tests/audio/synth.h"

using namespace choreo::audio;

TEST_CASE("stft: centred frames, frame count and sine magnitude") {
  CHECK(num_frames(1, 44100, 100) == 1);
  CHECK(num_frames(441, 44100, 100) == 1);
  CHECK(num_frames(442, 44100, 100) == 2);
  // An impulse at sample 441*7 is the centre of frame 7 (window maximum there).
  std::vector<float> x(44100, 0.f);
  x[441 * 7] = 1.f;
  const Spectrogram s = stft_magnitude(x.data(), x.size(), 44100, 2048, 100);
  REQUIRE(s.frames == 100);
  REQUIRE(s.bins == 1024);
  int best = 0;
  for (int f = 0; f < s.frames; ++f)
    if (s.row(f)[0] > s.row(best)[0]) best = f;
  CHECK(best == 7);
  CHECK(s.row(7)[0] == Approx(1.0).epsilon(1e-3));  // Hann's centre value
  // A full-scale sine on bin 100 peaks there with |X| ~ sum(window)/2 = (N-1)/4.
  std::vector<float> sine(44100);
  for (size_t i = 0; i < sine.size(); ++i) sine[i] = float(std::sin(2 * M_PI * 100 * 44100.0 / 2048 * double(i) / 44100));
  const Spectrogram t = stft_magnitude(sine.data(), sine.size(), 44100, 2048, 100);
  const float* row = t.row(50);
  CHECK(std::max_element(row, row + t.bins) - row == 100);
  CHECK(row[100] == Approx(2047 / 4.0).epsilon(0.01));
  // All-zero input: all-zero output (and no FFT work).
  std::vector<float> z(10000, 0.f);
  const Spectrogram zs = stft_magnitude(z.data(), z.size(), 44100, 1024, 100);
  CHECK(std::all_of(zs.data.begin(), zs.data.end(), [](float v) { return v == 0.f; }));
}

TEST_CASE("fft: split-format real FFT magnitudes match a plain DFT at every power-of-two size") {
  for (int n = 8; n <= 4096; n *= 2) {
    std::vector<float> x(static_cast<size_t>(n));  // [n] a sine off the bin grid plus a deterministic ramp-noise
    for (int i = 0; i < n; ++i) x[size_t(i)] = float(std::sin(0.37 * i) + 0.3 * (((i * 7919) % 1000) / 1000.0 - 0.5));
    std::vector<float> mag(static_cast<size_t>(n / 2));
    RealFftMagnitude fft(n);
    fft(x.data(), mag.data());
    double worst = 0, peak = 0;
    for (int k = 0; k < n / 2; ++k) {
      double re = 0, im = 0;
      for (int i = 0; i < n; ++i) {
        re += x[size_t(i)] * std::cos(2 * M_PI * double(k) * i / n);
        im -= x[size_t(i)] * std::sin(2 * M_PI * double(k) * i / n);
      }
      worst = std::max(worst, std::abs(std::hypot(re, im) - mag[size_t(k)]));
      peak = std::max(peak, std::hypot(re, im));
    }
    INFO("n " << n << " worst error " << worst << " of peak " << peak);
    CHECK(worst <= 1e-5 * peak);
  }
  CHECK_THROWS_AS(RealFftMagnitude(1000), std::invalid_argument);
  CHECK_THROWS_AS(RealFftMagnitude(4), std::invalid_argument);
  // A non-power-of-two even frame still goes through KissFFT, with the same magnitudes.
  std::vector<float> sine(4410);
  for (size_t i = 0; i < sine.size(); ++i) sine[i] = float(std::sin(2 * M_PI * 1000.0 * double(i) / 44100));
  const Spectrogram a = stft_magnitude(sine.data(), sine.size(), 44100, 2048, 100);
  const Spectrogram b = stft_magnitude(sine.data(), sine.size(), 44100, 2000, 100);
  const int ka = int(std::round(1000.0 / a.bin_hz)), kb = int(std::round(1000.0 / b.bin_hz));
  CHECK(a.row(5)[ka] == Approx(2048 / 4.0).epsilon(0.2));  // (off-bin: up to 1.4 dB Hann scalloping)
  CHECK(b.row(5)[kb] == Approx(2000 / 4.0).epsilon(0.2));
}

TEST_CASE("filterbank: madmom's log bands, unique bins, triangles") {
  FilterbankOptions o;
  o.bands_per_octave = 12;
  const LogFilterbank fb(1024, 44100.0 / 2048, o);  // madmom: 81 bands for 2048 @ 44.1 kHz, 12/oct, 30-17000 Hz
  CHECK(fb.bands() == 81);
  for (int b = 1; b < fb.bands(); ++b) CHECK(fb.centre_hz(b) > fb.centre_hz(b - 1));
  o.bands_per_octave = 24;
  CHECK(LogFilterbank(1024, 44100.0 / 2048, o).bands() > 81);
  // A sine at a band centre excites that band most.
  Spectrogram s;
  s.frames = 1;
  s.bins = 1024;
  s.data.assign(1024, 0.f);
  const int centre_bin = int(std::lround(fb.centre_hz(40) / (44100.0 / 2048)));
  s.data[size_t(centre_bin)] = 1.f;
  const Spectrogram out = fb.apply(s, false);
  CHECK(std::max_element(out.data.begin(), out.data.end()) - out.data.begin() == 40);
  CHECK(out.data[40] == Approx(1.0));
  // Normalised filters sum to 1.
  o.normalise = true;
  const LogFilterbank nf(1024, 44100.0 / 2048, o);
  Spectrogram ones = s;
  std::fill(ones.data.begin(), ones.data.end(), 1.f);
  const Spectrogram sums = nf.apply(ones, false);
  for (float v : sums.data) CHECK(v == Approx(1.0).epsilon(1e-4));
}

TEST_CASE("filterbank: the vectorised log10 compression is std::log10 of the linear bands, to 2 ulp") {
  FilterbankOptions o;
  o.bands_per_octave = 24;
  const LogFilterbank fb(1024, 44100.0 / 2048, o);
  std::vector<float> mag(1024), lin(size_t(fb.bands())), logged(size_t(fb.bands()));
  std::uint64_t state = 7;
  int worst_ulp = 0;
  for (int trial = 0; trial < 400; ++trial) {
    // Magnitudes over 12 decades, and a few all-zero frames (log10(1) = 0 exactly).
    for (float& m : mag) {
      state = state * 6364136223846793005ULL + 1442695040888963407ULL;
      m = trial % 50 == 0 ? 0.f : std::pow(10.f, float(state >> 40) / float(1 << 24) * 12.f - 6.f);
    }
    const float mul = trial % 2 ? 1.f : 1000.f;
    fb.apply_frame(mag.data(), lin.data(), false);
    fb.apply_frame(mag.data(), logged.data(), true, mul, 1.f);
    for (size_t b = 0; b < lin.size(); ++b) {
      const float want = std::log10(mul * lin[b] + 1.f);
      std::int32_t wi, gi;
      std::memcpy(&wi, &want, 4);
      std::memcpy(&gi, &logged[b], 4);
      worst_ulp = std::max(worst_ulp, std::abs(wi - gi));
      if (trial % 50 == 0) REQUIRE(logged[b] == 0.f);
    }
  }
  CHECK(worst_ulp <= 2);
  // Arguments that are not positive normal floats take std::log10's answers (add = 0 here).
  std::fill(mag.begin(), mag.end(), 0.f);
  fb.apply_frame(mag.data(), logged.data(), true, 1.f, 0.f);
  CHECK(std::isinf(logged[0]));
  CHECK(logged[0] < 0);
}

TEST_CASE("chroma: a pad's pitch classes are the three strongest bins (bin 0 = C)") {
  CHECK(pitch_class(261.63) == 0);
  CHECK(pitch_class(440.0) == 9);
  CHECK(pitch_class(493.88) == 11);
  struct Chord {
    std::vector<int> notes;
    std::vector<int> classes;
  };
  for (const Chord& c : {Chord{{60, 64, 67}, {0, 4, 7}},       // C major
                         Chord{{57, 60, 64}, {9, 0, 4}},       // A minor
                         Chord{{62, 66, 69}, {2, 6, 9}},       // D major
                         Chord{{43, 59, 62}, {7, 11, 2}}}) {   // G major with a low G (98 Hz)
    choreo::test::SynthSpec spec;
    spec.seconds = 4;
    spec.pad = c.notes;
    spec.noise = 0.01;
    spec.bpm = 100;  // drums on top: chroma must see through them
    const auto s = choreo::test::synthesize(spec);
    int frames = 0;
    const std::vector<float> ch = chroma(s.x, 44100, {}, &frames);
    REQUIRE(frames == 40);
    std::vector<double> mean(12, 0.0);
    for (int t = 5; t < frames - 5; ++t)
      for (int k = 0; k < 12; ++k) mean[size_t(k)] += ch[size_t(t) * 12 + size_t(k)];
    std::vector<int> order(12);
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](int a, int b) { return mean[size_t(a)] > mean[size_t(b)]; });
    std::vector<int> top(order.begin(), order.begin() + 3), want = c.classes;
    std::sort(top.begin(), top.end());
    std::sort(want.begin(), want.end());
    INFO("notes " << c.notes[0] << " " << c.notes[1] << " " << c.notes[2]);
    CHECK(top == want);
    for (float v : ch) CHECK((v >= 0.f && v <= 1.f));
  }
}
