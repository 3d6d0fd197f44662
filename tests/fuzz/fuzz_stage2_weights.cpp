// libFuzzer target: one file of the stage-2 weights pair (apps/method/stage2_weights.h) from
// memory: the options, the inpainting net they describe and its parameters.
#include <cstdint>

#include "apps/method/stage2_weights.h"
#include "tests/fuzz/fuzz_check.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  choreo::fuzz::expect_clean_refusal("fuzz_joint.safetensors", data, size, [&] {
    choreo::method::inpaint_net_from(choreo::parse_safetensors(data, size, "fuzz_joint.safetensors"));
  });
  return 0;
}
