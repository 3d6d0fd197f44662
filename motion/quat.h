// Quaternion helpers for motion: sign continuity over time, shortest-path slerp, geodesic angle,
// Euler angles in a named rotation order (for BVH), and the "smallest three" quantisation used by
// the motion pack. Quaternions are Eigen (w, x, y, z), unit length.
#pragma once
#include <cstdint>
#include <string>

#include <Eigen/Geometry>

namespace choreo::motion {

// q or -q, whichever is closer to `reference` (q and -q are the same rotation).
Eigen::Quaterniond align_sign(const Eigen::Quaterniond& q, const Eigen::Quaterniond& reference);
// Shortest-path spherical interpolation, t in [0, 1].
Eigen::Quaterniond slerp(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b, double t);
// Geodesic distance between two rotations in radians, in [0, pi]: 2 acos |<a, b>|.
double geodesic(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b);

// Euler angles (radians) for a rotation order such as "ZXY": R = R_Z(a0) * R_X(a1) * R_Y(a2),
// i.e. the BVH convention where channels are listed outermost first.
Eigen::Vector3d to_euler(const Eigen::Quaterniond& q, const std::string& order);
// The equivalent angle triple (either Euler solution, any multiple of 2 pi) closest to `previous`,
// so that curves exported frame by frame stay continuous.
Eigen::Vector3d to_euler_near(const Eigen::Quaterniond& q, const std::string& order, const Eigen::Vector3d& previous);
Eigen::Quaterniond from_euler(const Eigen::Vector3d& angles, const std::string& order);
// Throws std::invalid_argument unless `order` names X, Y and Z once each (e.g. "ZXY").
void from_euler_check(const std::string& order);

// "Smallest three": drop the largest-magnitude component (made positive), store the other three in
// [-1/sqrt2, 1/sqrt2] as `bits`-bit integers plus the dropped index. Max angular error below
// 5 / 2^bits rad (15 bits: 0.009 degrees).
std::uint64_t quantise_quat(const Eigen::Quaterniond& q, int bits);
Eigen::Quaterniond dequantise_quat(std::uint64_t code, int bits);

}  // namespace choreo::motion
