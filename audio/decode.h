// Decoding any audio file libsndfile reads (WAV, AIFF, FLAC, OGG/Vorbis, Opus, MP3, ...) into mono
// float samples, and bringing them to the 44.1 kHz analysis rate.
//
// Errors are std::runtime_error("<path>: <problem>") on one line: missing/unreadable file, empty
// file, not audio, unsupported rate (outside 8-192 kHz), truncated stream (for WAV and AIFF: fewer
// frames than the header promises), NaN/inf samples.
#pragma once
#include <string>
#include <vector>

namespace choreo::audio {

constexpr int kAnalysisRate = 44100;  // Hz: every feature is computed at this rate
constexpr int kMinRate = 8000, kMaxRate = 192000;

struct Audio {
  std::vector<float> samples;  // [n] mono, nominally in [-1, 1]
  int sample_rate = 0;         // Hz
  double duration() const { return sample_rate > 0 ? double(samples.size()) / sample_rate : 0.0; }
};

struct DecodedInfo {
  int source_rate = 0;      // Hz, as stored in the file
  int source_channels = 0;
  std::string format;       // libsndfile's name of the container/codec, e.g. "MPEG Layer 3"
  bool truncated = false;   // the stream ended before the length its header announces
  long long announced_frames = 0, decoded_frames = 0;
};

struct DecodeOptions {
  // A truncated stream (e.g. an interrupted download) is an error unless this is set; then the
  // decoded part is returned and DecodedInfo::truncated says what happened.
  bool allow_truncated = false;
};

// Decodes `path` to mono (the mean of the channels) at the file's own rate.
Audio decode_audio(const std::string& path, DecodedInfo* info = nullptr, const DecodeOptions& opt = {});

// decode_audio + band-limited resampling to kAnalysisRate.
Audio load_audio(const std::string& path, DecodedInfo* info = nullptr, const DecodeOptions& opt = {});

// Throws "<what>: sample N is NaN/inf" if any sample is not finite.
void check_finite(const std::vector<float>& x, const std::string& what);

}  // namespace choreo::audio
