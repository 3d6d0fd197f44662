// libFuzzer target: the expert choreography JSON reader (apps/method/choreography.h:
// parse_expert_dances), with each dance's beat totals.
#include <cstdint>
#include <string>

#include "apps/method/choreography.h"
#include "tests/fuzz/fuzz_check.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  choreo::fuzz::expect_clean_refusal("fuzz/C.json", data, size, [&] {
    for (const auto& d : choreo::method::parse_expert_dances(text, "fuzz/C.json")) {
      d.total_beats();
      d.beat_period_s();
    }
  });
  return 0;
}
