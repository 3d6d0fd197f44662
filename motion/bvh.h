// BVH (Biovision hierarchy) export and import. Files are written Y-up in centimetres with one
// declared Euler order for every joint (default ZXY: CHANNELS ... Zrotation Xrotation Yrotation),
// angles in degrees, Frame Time 1/fps. Our motions are Z-up millimetres (skeleton.h); the
// conversion is a rotation of the world by -90 degrees about X, applied to offsets, positions and
// (by conjugation) to every joint rotation, so the BVH opens upright in Blender and other viewers.
// Import reads any single-root BVH with rotation channels in any order (and position channels on
// the root), and converts back with the same options.
#pragma once
#include <string>

#include "motion/skeleton.h"

namespace choreo::motion {

struct BvhOptions {
  std::string order = "ZXY";  // rotation channel order written (outermost first)
  double units_per_mm = 0.1;  // 0.1: the file is in centimetres
  bool y_up = true;           // file is Y-up (converted from/to our Z-up)
};

std::string format_bvh(const Motion& m, const BvhOptions& opt = {});
void write_bvh(const std::string& path, const Motion& m, const BvhOptions& opt = {});  // atomic

// Throws std::runtime_error("<name>: line L: problem") on malformed input.
Motion parse_bvh(const std::string& text, const std::string& name, const BvhOptions& opt = {});
Motion read_bvh(const std::string& path, const BvhOptions& opt = {});

}  // namespace choreo::motion
