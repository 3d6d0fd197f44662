// libFuzzer target: the BVH reader must either parse or throw std::runtime_error on any input.
#include <cstdint>
#include <stdexcept>
#include <string>

#include "motion/bvh.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  try {
    const std::string text(reinterpret_cast<const char*>(data), size);
    const choreo::motion::Motion m = choreo::motion::parse_bvh(text, "fuzz.bvh");
    if (m.frames() > 0) choreo::motion::forward_kinematics(m, m.frames() - 1);
  } catch (const std::runtime_error&) {
  }
  return 0;
}
