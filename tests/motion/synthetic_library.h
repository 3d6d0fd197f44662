// A small CAU library of procedural clips (three units with motion, one without) for tests that
// write and load motion packs.
#pragma once
#include <string>

#include "motion/cau_library.h"
#include "motion/kinematic_beats.h"
#include "tests/motion/procedural.h"

namespace choreo::test {

inline motion::CauLibrary synthetic_library() {
  using namespace motion;
  CauLibrary lib;
  const char* tags[] = {"C-1-1", "C-2-1", "R-1-1"};
  for (int k = 0; k < 3; ++k) {
    CauClip c;
    c.tag = tags[k];
    c.dance_type = std::string(1, tags[k][0]);
    c.capture = "synth";
    c.beats = 4;
    c.motion = procedural_dance(161 + 40 * k);
    c.kinematic_beats = kinematic_beats(c.motion);
    c.beat_anchors = beat_anchors(c.kinematic_beats, c.motion.frames(), c.beats);
    lib.clips.push_back(c);
  }
  lib.skeletons["synth"] = lib.clips[0].motion.skeleton;
  lib.no_motion.push_back({"W-1-1", "capture missing", 2});
  return lib;
}

}  // namespace choreo::test
