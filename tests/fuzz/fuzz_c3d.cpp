// libFuzzer target: the C3D reader and marker extraction must either parse or throw
// std::runtime_error on any input, never crash, hang or touch memory out of bounds.
#include <cstdint>
#include <stdexcept>

#include "motion/c3d.h"
#include "motion/markers.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  try {
    const choreo::motion::C3dFile c = choreo::motion::parse_c3d(data, size, "fuzz.c3d");
    if (c.frames <= 64) {
      choreo::motion::MarkerData m = choreo::motion::extract_markers(c);
      choreo::motion::reject_spikes(m);
      choreo::motion::fill_gaps(m);
    }
  } catch (const std::runtime_error&) {
  }
  return 0;
}
