// Decoding and every bad input choreo must reject clearly: a missing file, an empty file, a text file named
// .wav, truncated FLAC and MP3, NaN/inf in a float WAV, one sample, an hour of silence.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>

#include <sndfile.h>

#include "audio/decode.h"
#include "audio/features.h"
#include "tests/audio/synth.h"
#include "tests/support/shared_data.h"

using namespace choreo::audio;
namespace fs = std::filesystem;

namespace {
std::string error_of(const std::string& path, const DecodeOptions& o = {}) {
  try {
    load_audio(path, nullptr, o);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST_CASE("decode: any rate and channel count -> mono at 44.1 kHz") {
  const std::string dir = choreo::test::make_temp_dir("decode");
  for (int rate : {8000, 22050, 44100, 48000, 96000, 192000}) {
    for (int ch : {1, 2, 6}) {
      std::vector<float> x(size_t(rate / 2) * size_t(ch));  // 0.5 s, 440 Hz in every channel at 0.5
      for (size_t i = 0; i < x.size() / size_t(ch); ++i)
        for (int c = 0; c < ch; ++c) x[i * size_t(ch) + size_t(c)] = float(0.5 * std::sin(2 * M_PI * 440 * double(i) / rate));
      const std::string p = dir + "/t" + std::to_string(rate) + "_" + std::to_string(ch) + ".flac";
      choreo::test::write_audio(p, x, rate, ch, SF_FORMAT_FLAC | SF_FORMAT_PCM_16);
      DecodedInfo info;
      const Audio a = load_audio(p, &info);
      CHECK(info.source_rate == rate);
      CHECK(info.source_channels == ch);
      CHECK(a.sample_rate == 44100);
      CHECK(a.samples.size() == size_t(22050));
      float peak = 0;
      for (size_t i = 2000; i < a.samples.size() - 2000; ++i) peak = std::max(peak, std::abs(a.samples[i]));
      INFO("rate " << rate << " channels " << ch << " format " << info.format);
      CHECK(peak == Approx(0.5).epsilon(0.01));
    }
  }
  // OGG/Vorbis round trip
  std::vector<float> x(44100);
  for (size_t i = 0; i < x.size(); ++i) x[i] = float(0.3 * std::sin(2 * M_PI * 440 * double(i) / 44100));
  choreo::test::write_audio(dir + "/v.ogg", x, 44100, 1, SF_FORMAT_OGG | SF_FORMAT_VORBIS);
  CHECK(load_audio(dir + "/v.ogg").samples.size() == Approx(44100).margin(2048));
  fs::remove_all(dir);
}

TEST_CASE("bad input: missing, empty, text named .wav, unsupported rate") {
  const std::string dir = choreo::test::make_temp_dir("bad");
  CHECK_THAT(error_of(dir + "/nope.wav"), Catch::Contains("nope.wav: no such file"));
  std::ofstream(dir + "/empty.wav").close();
  CHECK_THAT(error_of(dir + "/empty.wav"), Catch::Contains("empty.wav: empty file"));
  std::ofstream(dir + "/text.wav") << "this is not audio, just some text\n";
  CHECK_THAT(error_of(dir + "/text.wav"), Catch::Contains("text.wav: not a readable audio file"));
  CHECK_THAT(error_of(dir), Catch::Contains("is a directory"));
  std::vector<float> x(1000, 0.1f);
  choreo::test::write_audio(dir + "/slow.wav", x, 4000, 1, SF_FORMAT_WAV | SF_FORMAT_PCM_16);
  CHECK_THAT(error_of(dir + "/slow.wav"), Catch::Contains("4000 Hz is outside"));
  for (const std::string& msg : {error_of(dir + "/empty.wav"), error_of(dir + "/text.wav")}) CHECK(msg.find('\n') == std::string::npos);
  fs::remove_all(dir);
}

TEST_CASE("bad input: truncated FLAC is an error, or the decoded part when allowed") {
  const std::string dir = choreo::test::make_temp_dir("trunc");
  choreo::test::SynthSpec spec;
  spec.seconds = 10;
  const auto s = choreo::test::synthesize(spec);
  choreo::test::write_audio(dir + "/full.flac", s.x, 44100, 1, SF_FORMAT_FLAC | SF_FORMAT_PCM_16);
  // Cut near the end: the header (and the first frames) are intact, the stream breaks off.
  choreo::test::truncate_copy(dir + "/full.flac", dir + "/cut.flac", 0.9);
  CHECK_THAT(error_of(dir + "/cut.flac"), Catch::Contains("cut.flac: truncated"));
  DecodeOptions lenient;
  lenient.allow_truncated = true;
  DecodedInfo info;
  const Audio a = load_audio(dir + "/cut.flac", &info, lenient);
  CHECK(info.truncated);
  CHECK(a.duration() > 0.0);  // what libsndfile's FLAC reader recovers before the break
  CHECK(a.duration() < 9.9);
  // Cut early, libsndfile refuses to open it: still one line naming the file and the likely cause.
  choreo::test::truncate_copy(dir + "/full.flac", dir + "/early.flac", 0.3);
  const std::string early = error_of(dir + "/early.flac", lenient);
  INFO(early);
  CHECK((early.find("early.flac: truncated") != std::string::npos || early.find("early.flac: looks like FLAC") != std::string::npos ||
         early.find("early.flac: FLAC file with no decodable audio: truncated") != std::string::npos));
  fs::remove_all(dir);
}

TEST_CASE("bad input: a tiny FLAC whose header claims billions of frames is truncated, not an allocation") {
  const std::string dir = choreo::test::make_temp_dir("flaclen");
  const std::vector<float> x(2000, 0.25f);
  choreo::test::write_audio(dir + "/short.flac", x, 8000, 1, SF_FORMAT_FLAC | SF_FORMAT_PCM_16);
  std::string bytes;
  {
    std::ifstream in(dir + "/short.flac", std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  REQUIRE(bytes.compare(0, 4, "fLaC") == 0);
  // STREAMINFO's 36-bit total sample count ends at byte 25 (after the rate, channels and depth).
  const std::uint64_t claimed = (std::uint64_t{1} << 34) - 1;
  std::uint64_t field = 0;
  for (int i = 0; i < 8; ++i) field = field << 8 | static_cast<unsigned char>(bytes[static_cast<size_t>(18 + i)]);
  field = (field & ~((std::uint64_t{1} << 36) - 1)) | claimed;
  for (int i = 7; i >= 0; --i, field >>= 8) bytes[static_cast<size_t>(18 + i)] = static_cast<char>(field & 0xFF);
  {
    std::ofstream out(dir + "/claims.flac", std::ios::binary);
    out << bytes;
  }
  // 2^34 frames would be 64 GiB of floats if reserved up front.
  CHECK_THAT(error_of(dir + "/claims.flac"), Catch::StartsWith(dir + "/claims.flac: truncated"));
  fs::remove_all(dir);
}

TEST_CASE("bad input: a WAV or AIFF cut short of its header's length is truncated") {
  const std::string dir = choreo::test::make_temp_dir("truncwav");
  std::vector<float> x(size_t(30) * 22050 * 2);  // 30 s, stereo, 22.05 kHz
  for (size_t i = 0; i < x.size(); ++i) x[i] = float(0.3 * std::sin(0.01 * double(i)));
  DecodeOptions lenient;
  lenient.allow_truncated = true;
  for (const auto& [name, format] : std::vector<std::pair<std::string, int>>{{"full.wav", SF_FORMAT_WAV | SF_FORMAT_PCM_16},
                                                                             {"full_float.wav", SF_FORMAT_WAV | SF_FORMAT_FLOAT},
                                                                             {"full.aiff", SF_FORMAT_AIFF | SF_FORMAT_PCM_24}}) {
    const std::string full = dir + "/" + name, cut = dir + "/cut_" + name;
    choreo::test::write_audio(full, x, 22050, 2, format);
    CHECK(decode_audio(full).samples.size() == size_t(30) * 22050);
    choreo::test::truncate_copy(full, cut, 0.45);  // 13.5 s of 30 s
    const std::string err = error_of(cut);
    INFO(err);
    CHECK_THAT(err, Catch::Contains(cut + ": truncated") && Catch::Contains("30.0 s"));
    DecodedInfo info;
    const Audio a = decode_audio(cut, &info, lenient);
    CHECK(info.truncated);
    CHECK(info.announced_frames == 30 * 22050);
    CHECK(a.duration() == Approx(13.5).margin(0.05));
  }
  // A streamed WAV whose data size reads "unknown" (0xFFFFFFFF) is not called truncated.
  std::string bytes;
  {
    std::ifstream in(dir + "/full.wav", std::ios::binary);
    bytes.assign((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  }
  const size_t data = bytes.find("data");
  REQUIRE(data != std::string::npos);
  for (size_t i = 0; i < 4; ++i) bytes[data + 4 + i] = '\xff';
  std::ofstream(dir + "/streamed.wav", std::ios::binary) << bytes;
  CHECK(error_of(dir + "/streamed.wav").empty());
  fs::remove_all(dir);
}

TEST_CASE("stereo MP3: mpg123's own mixdown gives libsndfile's stereo samples averaged, to float rounding (real data)") {
  const std::string mp3 = choreo::test::shared_path("choreonet/music/W/5.mp3");
  const Audio a = decode_audio(mp3);
  SF_INFO si{};
  SNDFILE* f = sf_open(mp3.c_str(), SFM_READ, &si);
  REQUIRE(f);
  REQUIRE(si.channels == 2);
  std::vector<float> mean, block(2 * 65536);
  for (sf_count_t got; (got = sf_readf_float(f, block.data(), 65536)) > 0;)
    for (sf_count_t i = 0; i < got; ++i) mean.push_back(0.5f * (block[size_t(2 * i)] + block[size_t(2 * i + 1)]));
  sf_close(f);
  REQUIRE(a.samples.size() == mean.size());  // the same gapless trimming
  double worst = 0, peak = 0;
  for (size_t i = 0; i < mean.size(); ++i) {
    worst = std::max(worst, double(std::fabs(a.samples[i] - mean[i])));
    peak = std::max(peak, double(std::fabs(mean[i])));
  }
  CHECK(peak > 0.5);
  CHECK(worst < 1e-5 * peak);
  CHECK(worst > 0);  // it is mpg123's mixdown, not the average of its stereo output
}

TEST_CASE("bad input: truncated MP3 (real data)") {
  const std::string mp3 = choreo::test::shared_path("choreonet/music/C/1.mp3");
  const std::string dir = choreo::test::make_temp_dir("mp3");
  choreo::test::truncate_copy(mp3, dir + "/cut.mp3", 0.3);
  CHECK_THAT(error_of(dir + "/cut.mp3"), Catch::Contains("cut.mp3: truncated"));
  choreo::test::truncate_copy(mp3, dir + "/stub.mp3", 0.0005);  // a few hundred bytes: not even one frame of audio
  CHECK_FALSE(error_of(dir + "/stub.mp3").empty());
  fs::remove_all(dir);
}

TEST_CASE("bad input: NaN and inf in a float WAV are refused, naming the sample") {
  const std::string dir = choreo::test::make_temp_dir("nan");
  std::vector<float> x(4410, 0.1f);
  x[1234] = std::nanf("");
  choreo::test::write_audio(dir + "/nan.wav", x, 44100, 1, SF_FORMAT_WAV | SF_FORMAT_FLOAT);
  CHECK_THAT(error_of(dir + "/nan.wav"), Catch::Contains("nan.wav: sample 1234 is NaN"));
  x[1234] = 0.f;
  x[99] = INFINITY;
  choreo::test::write_audio(dir + "/inf.wav", x, 44100, 1, SF_FORMAT_WAV | SF_FORMAT_FLOAT);
  CHECK_THAT(error_of(dir + "/inf.wav"), Catch::Contains("inf.wav: sample 99 is infinite"));
  fs::remove_all(dir);
}

TEST_CASE("bad input: one sample gives a one-frame, beat-free result") {
  const std::string dir = choreo::test::make_temp_dir("one");
  choreo::test::write_audio(dir + "/one.wav", {0.5f}, 44100, 1, SF_FORMAT_WAV | SF_FORMAT_PCM_16);
  const Audio a = load_audio(dir + "/one.wav");
  REQUIRE(a.samples.size() == 1);
  const SongFeatures f = extract_features(a.samples);
  CHECK(f.frames == 1);
  CHECK(f.chroma_frames == 1);
  CHECK(f.beats.empty());
  CHECK(f.tempo == 0.0);
  CHECK(f.model_input().size() == 14);
  fs::remove_all(dir);
}

TEST_CASE("bad input: an hour of silence gives no beats and no onsets") {
  const std::string dir = choreo::test::make_temp_dir("silence");
  const std::vector<float> hour(size_t(3600) * 44100, 0.f);
  choreo::test::write_audio(dir + "/hour.flac", hour, 44100, 1, SF_FORMAT_FLAC | SF_FORMAT_PCM_16);  // tiny on disk
  const Audio a = load_audio(dir + "/hour.flac");
  CHECK(a.duration() == Approx(3600.0));
  const SongFeatures f = extract_features(a.samples);
  CHECK(f.frames == 360000);
  CHECK(f.beats.empty());
  CHECK(f.onsets.empty());
  CHECK(f.tempo == 0.0);
  fs::remove_all(dir);
}
