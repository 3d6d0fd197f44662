// See style_tempo.h.
#include "audio/style_tempo.h"

#include <algorithm>
#include <stdexcept>

namespace choreo::audio {

TempoRange style_tempo_range(const std::string& style) {
  // bars/min × beats per bar → bpm; then the range around it (the dataset's grids in brackets).
  if (style == "C") return {96, 144};  // 30–32 × 4 = 120–128  [113–126]
  if (style == "R") return {60, 110};  // 25–27 × 4 = 100–108  [67–96]
  if (style == "T") return {100, 150};  // 31–33 × 4 = 124–132  [127–129]
  if (style == "W") return {70, 110};  // 28–30 × 3 = 84–90    [82–98]
  throw std::invalid_argument("unknown dance style '" + style + "' (expected C, R, T or W)");
}

TempoRange danceable_tempo_range() {
  TempoRange u = style_tempo_range("C");
  for (const char* s : {"R", "T", "W"}) {
    const TempoRange r = style_tempo_range(s);
    u.min_bpm = std::min(u.min_bpm, r.min_bpm);
    u.max_bpm = std::max(u.max_bpm, r.max_bpm);
  }
  return u;
}

void use_style_tempo(DbnBeatOptions& dbn, const std::string& style) {
  const TempoRange r = style == "auto" ? danceable_tempo_range() : style_tempo_range(style);
  dbn.min_bpm = r.min_bpm;
  dbn.max_bpm = r.max_bpm;
}

}  // namespace choreo::audio
