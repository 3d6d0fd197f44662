// libFuzzer target: the stage-1 weights reader (apps/method/stage1_weights.h) from memory: the
// metadata (options, vocabulary, unit beats), the model it describes and its parameters.
#include <cstdint>

#include "apps/method/stage1_weights.h"
#include "tests/fuzz/fuzz_check.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  choreo::fuzz::expect_clean_refusal("fuzz_stage1.safetensors", data, size, [&] {
    choreo::method::stage1_model_from(choreo::parse_safetensors(data, size, "fuzz_stage1.safetensors"));
  });
  return 0;
}
