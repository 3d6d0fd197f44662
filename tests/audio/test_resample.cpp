// The band-limited resampler: pass-band flatness and stop-band attenuation measured on stepped
// sine sweeps, plus timing (a tone must come out in phase, not just at the right level).
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "audio/decimate.h"
#include "audio/resample.h"

using namespace choreo::audio;

namespace {
std::vector<float> tone(double hz, int rate, double seconds, double phase = 0) {
  std::vector<float> x(size_t(seconds * rate));
  for (size_t i = 0; i < x.size(); ++i) x[i] = float(std::sin(2 * M_PI * hz * double(i) / rate + phase));
  return x;
}
// Amplitude of the hz component in the middle half of y (least squares on sin/cos), and the RMS of
// what is left after subtracting the ideal unit sine that the input represents.
struct Fit {
  double amplitude, residual_rms, rms;
};
Fit fit(const std::vector<float>& y, double hz, int rate) {
  const size_t a = y.size() / 4, b = 3 * y.size() / 4;
  double ss = 0, sc = 0, cc = 0, ys = 0, yc = 0, res = 0, e = 0;
  for (size_t i = a; i < b; ++i) {
    const double w = 2 * M_PI * hz * double(i) / rate, s = std::sin(w), c = std::cos(w);
    ss += s * s, sc += s * c, cc += c * c, ys += y[i] * s, yc += y[i] * c;
    res += (y[i] - s) * (y[i] - s);
    e += double(y[i]) * y[i];
  }
  const double det = ss * cc - sc * sc;
  const double A = (ys * cc - yc * sc) / det, B = (yc * ss - ys * sc) / det;
  return {std::sqrt(A * A + B * B), std::sqrt(res / double(b - a)), std::sqrt(e / double(b - a))};
}
double db(double v) { return 20 * std::log10(std::max(v, 1e-20)); }
}  // namespace

TEST_CASE("resample: pass band is flat and in phase (stepped sweeps, 48k/22.05k/8k/96k -> 44.1k)") {
  for (int in_rate : {48000, 22050, 8000, 96000}) {
    const double lower_nyquist = 0.5 * std::min(in_rate, 44100);
    double worst_ripple = 0, worst_residual = -300;
    for (double f = 50; f <= 0.8 * lower_nyquist; f *= 1.25) {
      const std::vector<float> y = resample(tone(f, in_rate, 0.5), in_rate, 44100);
      REQUIRE(y.size() == size_t(std::ceil(0.5 * in_rate * 44100.0 / in_rate)));
      const Fit r = fit(y, f, 44100);
      worst_ripple = std::max(worst_ripple, std::abs(db(r.amplitude)));
      worst_residual = std::max(worst_residual, db(r.residual_rms / std::sqrt(0.5)));
    }
    INFO("input rate " << in_rate << ": ripple " << worst_ripple << " dB, residual " << worst_residual << " dB");
    CHECK(worst_ripple < 0.01);      // dB, up to 0.8 x the lower Nyquist frequency
    CHECK(worst_residual < -70.0);   // output matches the ideal sine sample by sample (timing)
  }
}

TEST_CASE("resample: stop band above the output Nyquist is attenuated by > 90 dB (96k and 192k -> 44.1k)") {
  for (int in_rate : {96000, 192000}) {
    double worst = -300;
    for (double f = 22100; f < 0.49 * in_rate; f *= 1.15) {
      const std::vector<float> y = resample(tone(f, in_rate, 0.3), in_rate, 44100);
      worst = std::max(worst, db(fit(y, 1000, 44100).rms / std::sqrt(0.5)));  // total output level
    }
    INFO("input rate " << in_rate << ": worst stop-band level " << worst << " dB");
    CHECK(worst < -90.0);
  }
}

TEST_CASE("resample: upsampling leaves no images above the input Nyquist (8k -> 44.1k)") {
  // A 3 kHz tone at 8 kHz has images at 5, 11, 13 kHz ...; the residual after removing the tone
  // is everything the resampler added.
  const std::vector<float> y = resample(tone(3000, 8000, 0.5), 8000, 44100);
  CHECK(db(fit(y, 3000, 44100).residual_rms / std::sqrt(0.5)) < -80.0);
}

TEST_CASE("resample: odd rates, identity, lengths") {
  const std::vector<float> x = tone(440, 44100, 0.2);
  CHECK(resample(x, 44100, 44100) == x);
  Resampler odd(44099, 44100);  // L = 44100: phases are rounded to the table
  CHECK(odd.phases() == 4096);
  const Fit r = fit(odd.process(tone(1000, 44099, 0.5)), 1000, 44100);
  CHECK(std::abs(db(r.amplitude)) < 0.01);
  CHECK(resample(std::vector<float>{1.f}, 48000, 44100).size() == 1);
}

TEST_CASE("decimate: keeps the chroma band, removes what would alias into it") {
  const std::vector<float> pass = decimate(tone(1000, 44100, 0.5), 44100, 4, 2200);
  CHECK(std::abs(db(fit(pass, 1000, 11025).amplitude)) < 0.05);
  // 9.5 kHz would alias to 11025 - 9500 = 1525 Hz, inside the chroma range.
  const std::vector<float> stop = decimate(tone(9500, 44100, 0.5), 44100, 4, 2200);
  CHECK(db(fit(stop, 1525, 11025).rms / std::sqrt(0.5)) < -70.0);
}
