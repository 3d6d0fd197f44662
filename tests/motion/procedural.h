// Procedural motion on the dance skeleton for unit tests: a body that sways, turns and swings its
// limbs with known frequencies, travelling across the floor.
#pragma once
#include <cmath>

#include "motion/skeleton.h"

namespace choreo::test {

inline motion::Skeleton procedural_skeleton() {
  using namespace motion;
  Skeleton s = dance_skeleton_topology();
  auto set = [&](int j, double x, double y, double z) { s.offsets[static_cast<size_t>(j)] = Eigen::Vector3d(x, y, z); };
  set(kSpine, -60, 0, 90); set(kChest, 0, 0, 120); set(kNeck, 0, 0, 210); set(kHead, 0, 0, 300);
  set(kLClavicle, 0, 0, 210); set(kLUpperArm, 0, 150, 0); set(kLForearm, 0, 290, 0); set(kLHand, 0, 250, 0);
  set(kRClavicle, 0, 0, 210); set(kRUpperArm, 0, -150, 0); set(kRForearm, 0, -290, 0); set(kRHand, 0, -250, 0);
  set(kLThigh, 0, 85, 0); set(kLShank, 0, 0, -400); set(kLFoot, 0, 0, -390); set(kLToe, 130, 10, -70);
  set(kRThigh, 0, -85, 0); set(kRShank, 0, 0, -400); set(kRFoot, 0, 0, -390); set(kRToe, 130, -10, -70);
  s.end_sites[kHead] = {0, 0, 100};
  s.end_sites[kLHand] = {0, 80, 0};
  s.end_sites[kRHand] = {0, -80, 0};
  s.end_sites[kLToe] = {50, 0, 0};
  s.end_sites[kRToe] = {50, 0, 0};
  return s;
}

// Every joint rotates about a fixed axis with angle a_j sin(2 pi f_j t + phase_j); the root
// walks along +x at 300 mm/s and turns slowly.
inline motion::Motion procedural_dance(int frames, double fps = 80) {
  using namespace motion;
  Motion m;
  m.skeleton = procedural_skeleton();
  m.fps = fps;
  m.resize(frames);
  for (int f = 0; f < frames; ++f) {
    const double t = f / fps;
    m.root_pos[static_cast<size_t>(f)] = Eigen::Vector3d(300 * t, 20 * std::sin(2 * M_PI * 0.5 * t), 950 + 15 * std::sin(2 * M_PI * t));
    for (int j = 0; j < m.joints(); ++j) {
      const Eigen::Vector3d axis = Eigen::Vector3d(std::sin(j * 1.3), std::cos(j * 0.7), 0.5 + 0.1 * j).normalized();
      const double a = j == 0 ? 0.3 * t : 0.5 * std::sin(2 * M_PI * (0.5 + 0.1 * j) * t + j);
      m.q(f, j) = Eigen::Quaterniond(Eigen::AngleAxisd(a, axis));
    }
  }
  return m;
}

}  // namespace choreo::test
