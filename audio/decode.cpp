// libsndfile decoding to mono float (see decode.h); stereo MP3 is read through libmpg123 (the
// decoder libsndfile itself uses) with the decoder's own mixdown.
#include "audio/decode.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include <mpg123.h>
#include <sndfile.h>

#include "audio/resample.h"
#include "core/io.h"

namespace choreo::audio {
namespace {

[[noreturn]] void fail(const std::string& path, const std::string& problem) {
  throw std::runtime_error(path + ": " + problem);
}

struct SndFile {
  SNDFILE* f = nullptr;
  ~SndFile() {
    if (f) sf_close(f);
  }
};

std::string format_name(int format) {
  SF_FORMAT_INFO fi{};
  fi.format = format & SF_FORMAT_TYPEMASK;
  std::string s = sf_command(nullptr, SFC_GET_FORMAT_INFO, &fi, sizeof(fi)) == 0 && fi.name ? fi.name : "?";
  SF_FORMAT_INFO si{};
  si.format = format & SF_FORMAT_SUBMASK;
  if (sf_command(nullptr, SFC_GET_FORMAT_INFO, &si, sizeof(si)) == 0 && si.name) s += std::string(" / ") + si.name;
  return s;
}

std::string seconds(sf_count_t frames, int rate) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f s", double(frames) / rate);
  return buf;
}

// The container a file's first bytes announce, or "" if none we know: tells "corrupt audio" from
// "not audio at all" when libsndfile refuses a file.
std::string audio_signature(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return "";
  unsigned char b[12] = {0};
  const size_t n = std::fread(b, 1, sizeof b, f);
  std::fclose(f);
  auto is = [&](const char* m, size_t off = 0) { return n >= off + std::strlen(m) && std::memcmp(b + off, m, std::strlen(m)) == 0; };
  if (is("fLaC")) return "FLAC";
  if (is("RIFF") && is("WAVE", 8)) return "WAV";
  if (is("OggS")) return "OGG";
  if (is("FORM")) return "AIFF";
  if (is("ID3") || (n >= 2 && b[0] == 0xFF && (b[1] & 0xE0) == 0xE0)) return "MP3";
  return "";
}

// Sample frames a WAV or AIFF header promises, or -1 if it promises nothing we can trust.
// libsndfile sizes these from the file when the header claims more than is there, so a cut
// download reads as a shorter, whole file; the header's own count tells the difference.
//   WAV:  the "data" chunk's byte count / the "fmt " chunk's block align (plain PCM or float only:
//         compressed blocks hold several frames). 0 and 0xFFFFFFFF mean "length unknown"
//         (streamed output) and are not trusted.
//   AIFF: the "COMM" chunk's numSampleFrames.
long long header_frames(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return -1;
  auto u32 = [](const unsigned char* b, bool big) {
    return big ? (std::uint32_t(b[0]) << 24 | std::uint32_t(b[1]) << 16 | std::uint32_t(b[2]) << 8 | b[3])
               : (std::uint32_t(b[3]) << 24 | std::uint32_t(b[2]) << 16 | std::uint32_t(b[1]) << 8 | b[0]);
  };
  unsigned char head[12];
  long long result = -1;
  if (std::fread(head, 1, 12, f) == 12) {
    const bool wav = std::memcmp(head, "RIFF", 4) == 0 && std::memcmp(head + 8, "WAVE", 4) == 0;
    const bool aiff = std::memcmp(head, "FORM", 4) == 0 && (std::memcmp(head + 8, "AIFF", 4) == 0 || std::memcmp(head + 8, "AIFC", 4) == 0);
    long long block_align = 0;
    bool plain = false;
    unsigned char ch[8];
    // Walk the chunks up to the audio data (at most 64 of them: a header is not a maze).
    for (int n = 0; (wav || aiff) && n < 64 && std::fread(ch, 1, 8, f) == 8; ++n) {
      const std::uint32_t size = u32(ch + 4, aiff);
      const long next = std::ftell(f) + long(size) + long(size & 1);  // chunks are padded to even sizes
      if (wav && std::memcmp(ch, "fmt ", 4) == 0 && size >= 16) {
        unsigned char fmt[16];
        if (std::fread(fmt, 1, 16, f) != 16) break;
        const unsigned tag = fmt[0] | unsigned(fmt[1]) << 8;
        plain = tag == 1 || tag == 3 || tag == 0xFFFE;  // PCM, IEEE float, extensible
        block_align = fmt[12] | (long long)(fmt[13]) << 8;
      } else if (wav && std::memcmp(ch, "data", 4) == 0) {
        if (plain && block_align > 0 && size != 0 && size != 0xFFFFFFFFu) result = (long long)size / block_align;
        break;
      } else if (aiff && std::memcmp(ch, "COMM", 4) == 0 && size >= 6) {
        unsigned char comm[6];
        if (std::fread(comm, 1, 6, f) == 6) result = u32(comm + 2, true);
        break;
      }
      if (std::fseek(f, next, SEEK_SET) != 0) break;
    }
  }
  std::fclose(f);
  return result;
}

struct Mpg123 {
  mpg123_handle* h = nullptr;
  ~Mpg123() {
    if (h) mpg123_delete(h);
  }
};

// Decodes a stereo MP3 to mono with mpg123's mixdown, appending to `out`. mpg123 mixes the two
// channels' spectra before its synthesis filterbank, which then runs once instead of twice: about
// a sixth less decoding time than libsndfile's stereo output mixed afterwards, with the same
// samples to float rounding (both are the mean of the channels; the same gapless trimming, so
// the same length). Returns false if mpg123 will not give mono float at `rate` (the caller then
// decodes through libsndfile); sets *error to mpg123's message if the stream breaks off.
bool decode_mp3_mono(const std::string& path, long rate, std::vector<float>* out, std::string* error) {
  int err = MPG123_OK;
  Mpg123 m;
  m.h = mpg123_new(nullptr, &err);
  if (!m.h) return false;
  if (mpg123_param(m.h, MPG123_FLAGS, MPG123_MONO_MIX | MPG123_GAPLESS | MPG123_QUIET, 0) != MPG123_OK ||
      mpg123_param(m.h, MPG123_ADD_FLAGS, MPG123_FORCE_FLOAT, 0) != MPG123_OK || mpg123_format_none(m.h) != MPG123_OK ||
      mpg123_format(m.h, rate, MPG123_MONO, MPG123_ENC_FLOAT_32) != MPG123_OK || mpg123_open(m.h, path.c_str()) != MPG123_OK)
    return false;
  long got_rate = 0;
  int channels = 0, encoding = 0;
  if (mpg123_getformat(m.h, &got_rate, &channels, &encoding) != MPG123_OK || got_rate != rate || channels != 1 ||
      encoding != MPG123_ENC_FLOAT_32)
    return false;
  std::vector<float> block(65536);
  for (;;) {
    size_t bytes = 0;
    const int r = mpg123_read(m.h, block.data(), block.size() * sizeof(float), &bytes);
    out->insert(out->end(), block.begin(), block.begin() + static_cast<std::ptrdiff_t>(bytes / sizeof(float)));
    if (r == MPG123_DONE) break;
    if (r == MPG123_NEW_FORMAT) return false;  // a stream whose format changes midway: libsndfile's way
    if (r != MPG123_OK) {
      *error = mpg123_strerror(m.h);
      break;
    }
  }
  return true;
}

}  // namespace

void check_finite(const std::vector<float>& x, const std::string& what) {
  for (size_t i = 0; i < x.size(); ++i)
    if (!std::isfinite(x[i]))
      throw std::runtime_error(what + ": sample " + std::to_string(i) + " is " + (std::isnan(x[i]) ? "NaN" : "infinite") +
                               " (the audio data is corrupt)");
}

Audio decode_audio(const std::string& path, DecodedInfo* info, const DecodeOptions& opt) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(path, ec)) fail(path, "no such file");
  if (fs::is_directory(path, ec)) fail(path, "is a directory, not an audio file");
  require_regular_file(path);  // a FIFO or a device would block sf_open
  const auto bytes = fs::file_size(path, ec);
  if (ec) fail(path, "cannot read file size (" + ec.message() + ")");
  if (bytes == 0) fail(path, "empty file (0 bytes)");

  SF_INFO si{};
  SndFile sf;
  sf.f = sf_open(path.c_str(), SFM_READ, &si);
  if (!sf.f) {
    std::string why = sf_strerror(nullptr);
    const std::string kind = audio_signature(path);
    if (!kind.empty()) fail(path, "looks like " + kind + " but cannot be decoded: truncated or corrupt (libsndfile: " + why + ")");
    fail(path, "not a readable audio file (libsndfile: " + why + ")");
  }
  if (si.channels < 1) fail(path, "has no audio channels");
  if (si.samplerate < kMinRate || si.samplerate > kMaxRate)
    fail(path, "sample rate " + std::to_string(si.samplerate) + " Hz is outside the supported 8000-192000 Hz");
  if (info) {
    info->source_rate = si.samplerate;
    info->source_channels = si.channels;
    info->format = format_name(si.format);
  }
  // Read in blocks and mix down; `frames` may be an estimate (MP3), so read until the stream ends.
  const int ch = si.channels;
  const sf_count_t block = 65536;
  std::vector<float> buf(static_cast<size_t>(block * ch));
  Audio out;
  out.sample_rate = si.samplerate;
  // Reserve what the header announces, but never more than the file could plausibly hold (a
  // header's length is a claim: a 94-byte FLAC may announce 2^34 frames).
  const sf_count_t plausible = std::max<sf_count_t>(sf_count_t(1) << 20, sf_count_t(bytes) * 16);
  if (si.frames > 0) out.samples.reserve(size_t(std::min<sf_count_t>(si.frames, plausible)));
  const float inv = 1.0f / float(ch);
  std::string mp3_error;
  const bool mp3_mono = (si.format & SF_FORMAT_TYPEMASK) == SF_FORMAT_MPEG && ch == 2 &&
                        decode_mp3_mono(path, si.samplerate, &out.samples, &mp3_error);
  if (!mp3_mono) out.samples.clear();  // mpg123 declined before any audio: read it all through libsndfile
  for (; !mp3_mono;) {
    const sf_count_t got = sf_readf_float(sf.f, buf.data(), block);
    if (got <= 0) break;
    // Mix down in place (frame i only reads samples at or after i·ch), then append: growing by
    // insert writes each sample once, where resize would zero the song's length first.
    if (ch == 2) {
      for (sf_count_t i = 0; i < got; ++i) buf[size_t(i)] = (buf[size_t(2 * i)] + buf[size_t(2 * i + 1)]) * inv;
    } else if (ch > 2) {
      for (sf_count_t i = 0; i < got; ++i) {
        float s = 0.f;
        for (int c = 0; c < ch; ++c) s += buf[size_t(i * ch + c)];
        buf[size_t(i)] = s * inv;
      }
    }
    out.samples.insert(out.samples.end(), buf.begin(), buf.begin() + got);
  }
  const int err = mp3_mono ? (mp3_error.empty() ? SF_ERR_NO_ERROR : SF_ERR_MALFORMED_FILE) : sf_error(sf.f);
  const std::string why = mp3_mono ? "mpg123: " + mp3_error : std::string("libsndfile: ") + sf_strerror(sf.f);
  if (out.samples.empty()) {
    if (err != SF_ERR_NO_ERROR) fail(path, "decoding failed (" + why + ")");
    const std::string kind = audio_signature(path);
    fail(path, kind.empty() || si.frames == 0 ? "contains no audio samples"
                                              : kind + " file with no decodable audio: truncated or corrupt");
  }
  // libsndfile reports an unreadable length as SF_COUNT_MAX (seen on cut FLAC files, whose reader
  // then stops at the break without an error): treat it as truncation, with an honest message.
  const bool length_unknown = si.frames == SF_COUNT_MAX;
  if (length_unknown) {
    if (!opt.allow_truncated)
      fail(path, "truncated or corrupt: the stream length is unreadable and decoding stopped after " +
                     seconds(sf_count_t(out.samples.size()), si.samplerate));
    if (info) {
      info->truncated = true;
      info->decoded_frames = (long long)out.samples.size();
    }
    si.frames = 0;
  }
  if (err != SF_ERR_NO_ERROR) {  // the stream broke off after some audio: a cut or corrupt file
    if (!opt.allow_truncated)
      fail(path, "truncated or corrupt: decoding stopped after " + seconds(sf_count_t(out.samples.size()), si.samplerate) +
                     " (" + why + ")");
    if (info) {
      info->truncated = true;
      info->announced_frames = si.frames;
      info->decoded_frames = (long long)out.samples.size();
    }
  }
  // A stream that ends well before the length its header announces is truncated. (MP3 lengths
  // without a Xing/Info header are estimates, so allow a little slack.)
  const int major = si.format & SF_FORMAT_TYPEMASK;
  const double slack = major == SF_FORMAT_MPEG ? 0.02 : 0.0;
  if (major == SF_FORMAT_WAV || major == SF_FORMAT_WAVEX || major == SF_FORMAT_AIFF)
    si.frames = std::max<sf_count_t>(si.frames, header_frames(path));
  if (si.frames > 0 && double(out.samples.size()) < double(si.frames) * (1.0 - slack) - 1.0) {
    if (!opt.allow_truncated)
      fail(path, "truncated: the header announces " + std::to_string(si.frames) + " frames (" +
                     seconds(si.frames, si.samplerate) + ") but only " + std::to_string(out.samples.size()) + " (" +
                     seconds(sf_count_t(out.samples.size()), si.samplerate) + ") could be decoded");
    if (info) {
      info->truncated = true;
      info->announced_frames = si.frames;
      info->decoded_frames = (long long)out.samples.size();
    }
  }
  check_finite(out.samples, path);
  return out;
}

Audio load_audio(const std::string& path, DecodedInfo* info, const DecodeOptions& opt) {
  Audio a = decode_audio(path, info, opt);
  if (a.sample_rate != kAnalysisRate) {
    a.samples = resample(a.samples, a.sample_rate, kAnalysisRate);
    a.sample_rate = kAnalysisRate;
  }
  return a;
}

}  // namespace choreo::audio
