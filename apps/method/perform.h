// Stage 2's whole job on a generated CAU sequence: every unit's clip warped onto its beats of the
// song, the clips root-aligned and stitched, and the transitions filled — by the inpainting nets
// when they are given, by linear blending otherwise.
#pragma once
#include <vector>

#include "apps/method/choreography.h"
#include "apps/method/stage1.h"
#include "apps/method/stage2.h"
#include "motion/foot_plant.h"
#include "motion/motion_pack.h"
#include "motion/stitch.h"

namespace choreo::method {

// [V] true for the CAUs that `pack` has a clip for (the units generation may choose for a dance).
std::vector<bool> units_with_motion(const Vocabulary& vocab, const motion::MotionPack& pack);

// `units` as generated over `beats` (song times, s); `inpaint` null or not loaded: linear blending.
// With `plant`, every transition then has its feet planted (motion/foot_plant.h).
motion::StitchedDance perform_units(const std::vector<GeneratedUnit>& units, const std::vector<double>& beats,
                                    const motion::MotionPack& pack, InpaintModels* inpaint,
                                    const motion::FootPlantOptions* plant = nullptr);

}  // namespace choreo::method
