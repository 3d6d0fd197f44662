// libFuzzer target: the event-time file reader (audio/times_io.h: parse_times), and the times it
// accepts formatted back.
#include <cstdint>
#include <string>

#include "audio/times_io.h"
#include "tests/fuzz/fuzz_check.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  choreo::fuzz::expect_clean_refusal("fuzz.beats", data, size, [&] {
    choreo::audio::format_times(choreo::audio::parse_times(text, "fuzz.beats", choreo::audio::EmptyTimes::allow));
  });
  return 0;
}
