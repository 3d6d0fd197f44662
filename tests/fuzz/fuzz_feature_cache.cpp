// libFuzzer target: the song feature cache reader (apps/method/song_cache.h: song_from_cache)
// on a safetensors file from memory. The target asks for kCacheKey, with which the seeds are keyed.
#include <cstdint>

#include "apps/method/song_cache.h"
#include "tests/fuzz/fuzz_check.h"
#include "tests/fuzz/fuzz_models.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  choreo::fuzz::expect_clean_refusal("fuzz_cache.safetensors", data, size, [&] {
    const auto f = choreo::parse_safetensors(data, size, "fuzz_cache.safetensors");
    choreo::method::song_from_cache(f, choreo::fuzz::kCacheKey);
  });
  return 0;
}
