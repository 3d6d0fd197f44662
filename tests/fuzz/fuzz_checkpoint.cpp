// libFuzzer target: checkpoint metadata (nn/checkpoint.h: checkpoint_info) and a full load into a
// small module with an Adam optimizer and a plateau scheduler, from memory.
#include <cstdint>

#include "nn/checkpoint.h"
#include "tests/fuzz/fuzz_check.h"
#include "tests/fuzz/fuzz_models.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  using namespace choreo;
  fuzz::expect_clean_refusal("fuzz.ckpt", data, size, [&] {
    const SafetensorsFile f = parse_safetensors(data, size, "fuzz.ckpt");
    nn::checkpoint_info(f);
    fuzz::TinyModule model;
    Adam opt(model.named_parameters());
    ReduceLROnPlateau sched(opt);
    nn::load_checkpoint(f, model, &opt, &sched);
  });
  return 0;
}
