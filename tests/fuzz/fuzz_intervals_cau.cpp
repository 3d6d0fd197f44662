// libFuzzer target: the motion library's movement_interval.csv reader
// (motion/movement_intervals.h: parse_movement_intervals).
#include <cstdint>
#include <string>

#include "motion/movement_intervals.h"
#include "tests/fuzz/fuzz_check.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  choreo::fuzz::expect_clean_refusal("fuzz.csv", data, size, [&] { choreo::motion::parse_movement_intervals(text, "fuzz.csv"); });
  return 0;
}
