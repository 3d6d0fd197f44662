// libFuzzer target: the safetensors reader (core/safetensors.h) from memory, then every tensor read.
#include <cstdint>

#include "core/safetensors.h"
#include "tests/fuzz/fuzz_check.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  choreo::fuzz::expect_clean_refusal("fuzz.safetensors", data, size, [&] {
    const choreo::SafetensorsFile f = choreo::parse_safetensors(data, size, "fuzz.safetensors");
    double sum = 0;
    for (const auto& [name, t] : f.tensors)
      for (choreo::index_t i = 0; i < t.numel(); ++i) sum += t.data()[i];
    if (sum == 1.5) f.at("no such tensor");  // a refusal naming the file, when reached
  });
  return 0;
}
