// The tempo each ballroom dance is played at, as a prior for beat tracking when the user names the
// dance. Competition conventions are given in bars per minute (WDSF/ISTD: cha-cha 30–32, rumba
// 25–27, tango 31–33, slow waltz 28–30); the ranges below are in beats per minute, widened to
// cover the dataset's annotated grids (its rumbas run at 67–96 bpm, slower than the 100–108 of a
// competition rumba; see docs/audio.md) and kept narrower than an octave, so that one metrical
// level only fits in each. With no dance named, `choreo dance` tracks within their union.
#pragma once
#include <string>

#include "audio/dbn_beats.h"

namespace choreo::audio {

struct TempoRange {
  double min_bpm = 0, max_bpm = 0;
};

// C (cha-cha), R (rumba), T (tango), W (waltz). Throws std::invalid_argument on any other name.
TempoRange style_tempo_range(const std::string& style);
// The union of the four ranges: every tempo one of these dances is counted at (60–150 bpm).
TempoRange danceable_tempo_range();
// Narrows the tracker's tempo range to the dance's; "auto" (no dance named) to the union of the
// four, which still rules out the tempi no dance here is counted at (a double above 150 bpm).
// Throws std::invalid_argument on any other name.
void use_style_tempo(DbnBeatOptions& dbn, const std::string& style);

}  // namespace choreo::audio
