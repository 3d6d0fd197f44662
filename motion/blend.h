// Linear blending, the paper's baseline for transitions: the `len` frames from `start` are replaced
// by interpolation between the pose just before (frame start-1) and the pose just after (frame
// start+len): slerp for every joint rotation, lerp for the root, weight (i+1)/(len+1) for frame
// start+i. This is the same gap an inpainting model fills (64 frames inside a 192-frame window in
// ChoreoNet), so the two can be swapped.
#pragma once
#include "motion/skeleton.h"

namespace choreo::motion {

// Requires 1 <= start and start + len < frames (both bounding poses exist).
void blend_linear(Motion& m, int start, int len);

}  // namespace choreo::motion
