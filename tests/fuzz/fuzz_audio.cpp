// libFuzzer target: audio decoding through libsndfile (audio/decode.h: decode_audio, the wrapper
// that checks the header's promises, truncation and the samples). The decoder reads files, so each
// input is written to one temporary file first; odd-sized inputs are decoded with allow_truncated.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "audio/decode.h"
#include "tests/fuzz/fuzz_check.h"

namespace {
const std::string& temp_path() {
  static const std::string path = [] {
    const char* dir = std::getenv("TMPDIR");
    std::string p = std::string(dir && *dir ? dir : "/tmp") + "/choreo-fuzz-audio-" + std::to_string(getpid());
    std::atexit([] { std::remove(temp_path().c_str()); });
    return p;
  }();
  return path;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  const std::string& path = temp_path();
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) std::abort();
  if (size > 0 && std::fwrite(data, 1, size, f) != size) std::abort();
  std::fclose(f);
  choreo::audio::DecodeOptions opt;
  opt.allow_truncated = size % 2 == 1;
  choreo::fuzz::expect_clean_refusal(path, data, size, [&] {
    choreo::audio::DecodedInfo info;
    choreo::audio::decode_audio(path, &info, opt);
  });
  return 0;
}
