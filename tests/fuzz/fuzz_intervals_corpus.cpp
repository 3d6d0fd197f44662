// libFuzzer target: the stage-1 corpus's movement_interval.csv reader (apps/method/choreography.h:
// parse_cau_tags, with the beat counts) and the vocabulary built from its tags.
#include <cstdint>
#include <map>
#include <string>

#include "apps/method/choreography.h"
#include "tests/fuzz/fuzz_check.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  choreo::fuzz::expect_clean_refusal("fuzz.csv", data, size, [&] {
    std::map<std::string, int> beats;
    choreo::method::Vocabulary::from_tags(choreo::method::parse_cau_tags(text, "fuzz.csv", &beats));
  });
  return 0;
}
