// Synthetic test audio with exactly known beats and onsets: kick-like hits on the beats, hi-hat-like
// noise bursts on the off-beats (optionally swung), a tempo that may drift linearly, white noise and
// a sustained chord pad. Also a libsndfile writer so tests can make files of any format.
#pragma once
#include <cmath>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <sndfile.h>

namespace choreo::test {

struct SynthSpec {
  double bpm = 120, end_bpm = 0;  // end_bpm > 0: tempo drifts linearly from bpm to end_bpm
  double seconds = 20;
  int sample_rate = 44100;
  double start = 0.5;             // s, first beat
  bool offbeats = true;           // hi-hat between the beats
  double swing = 0.5;             // off-beat position within the beat (0.5 straight, 0.667 swung)
  double noise = 0.0;             // white-noise amplitude
  std::vector<int> pad;           // MIDI notes of a sustained pad (e.g. 60, 64, 67)
  double pad_level = 0.1;
  std::uint32_t seed = 1;
};

struct Synth {
  std::vector<float> x;
  std::vector<double> beats, onsets;  // s
};

inline double midi_hz(int note) { return 440.0 * std::pow(2.0, (note - 69) / 12.0); }

inline Synth synthesize(const SynthSpec& s) {
  Synth out;
  const size_t n = size_t(s.seconds * s.sample_rate);
  out.x.assign(n, 0.f);
  std::mt19937 rng(s.seed);
  std::normal_distribution<float> gauss(0.f, 1.f);
  const double end_bpm = s.end_bpm > 0 ? s.end_bpm : s.bpm;
  auto kick = [&](double t) {
    const size_t i0 = size_t(t * s.sample_rate);
    for (size_t k = 0; k < size_t(0.8 * s.sample_rate) && i0 + k < n; ++k) {  // 10 time constants: no offset click
      const double tt = double(k) / s.sample_rate;
      const double f = 50 + 100 * std::exp(-tt / 0.03);  // pitch drop, like a kick drum
      out.x[i0 + k] += float(0.6 * std::exp(-tt / 0.08) * std::sin(2 * M_PI * f * tt) + (k < 200 ? 0.3 * gauss(rng) * (1 - k / 200.0) : 0));
    }
  };
  auto hat = [&](double t) {
    const size_t i0 = size_t(t * s.sample_rate);
    float prev = 0;
    for (size_t k = 0; k < size_t(0.15 * s.sample_rate) && i0 + k < n; ++k) {
      const float w = gauss(rng);
      const float hp = w - prev;  // first difference: bright noise
      prev = w;
      out.x[i0 + k] += float(0.12 * std::exp(-double(k) / s.sample_rate / 0.015) * hp);
    }
  };
  double t = s.start;
  while (t < s.seconds - 0.3) {
    const double bpm = s.bpm + (end_bpm - s.bpm) * (t / s.seconds);
    const double period = 60.0 / bpm;
    out.beats.push_back(t);
    out.onsets.push_back(t);
    kick(t);
    if (s.offbeats && t + s.swing * period < s.seconds - 0.3) {
      out.onsets.push_back(t + s.swing * period);
      hat(t + s.swing * period);
    }
    t += period;
  }
  for (int note : s.pad) {
    const double f = midi_hz(note);
    for (size_t i = 0; i < n; ++i) {  // with two weaker harmonics, like a soft synth pad
      const double tt = double(i) / s.sample_rate;
      out.x[i] += float(s.pad_level * (std::sin(2 * M_PI * f * tt) + 0.3 * std::sin(4 * M_PI * f * tt) + 0.1 * std::sin(6 * M_PI * f * tt)));
    }
  }
  if (s.noise > 0)
    for (float& v : out.x) v += float(s.noise) * gauss(rng);
  return out;
}

// Writes interleaved float samples with libsndfile; format e.g. SF_FORMAT_WAV | SF_FORMAT_PCM_16.
inline void write_audio(const std::string& path, const std::vector<float>& interleaved, int sample_rate, int channels, int format) {
  SF_INFO info{};
  info.samplerate = sample_rate;
  info.channels = channels;
  info.format = format;
  SNDFILE* f = sf_open(path.c_str(), SFM_WRITE, &info);
  if (!f) throw std::runtime_error(path + ": cannot write: " + sf_strerror(nullptr));
  if ((format & SF_FORMAT_SUBMASK) == SF_FORMAT_FLOAT) {
    int off = SF_FALSE;  // store the raw float values: NaN and out-of-range samples survive
    sf_command(f, SFC_SET_NORM_FLOAT, nullptr, off);
  }
  sf_writef_float(f, interleaved.data(), sf_count_t(interleaved.size() / size_t(channels)));
  sf_close(f);
}

// Copies the first `keep` fraction of a file's bytes (a stream that breaks off, header intact).
inline void truncate_copy(const std::string& from, const std::string& to, double keep) {
  std::ifstream in(from, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::ofstream(to, std::ios::binary).write(bytes.data(), std::streamsize(double(bytes.size()) * keep));
}

}  // namespace choreo::test
