// libFuzzer target: the `mocap stitch --cau` list (motion/cau_list.h), whose refusals are
// std::invalid_argument (the command shows them as usage errors).
#include <cstdint>
#include <stdexcept>
#include <string>

#include "motion/cau_list.h"
#include "tests/fuzz/fuzz_check.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    choreo::motion::parse_cau_list(text, "fuzz.list");
  } catch (const std::invalid_argument& e) {
    choreo::fuzz::check_message(e.what(), "fuzz.list", text);
  }
  return 0;
}
