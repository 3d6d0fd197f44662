// Anthropometric constants and the marker-geometry primitives the skeleton solver builds on: the
// hip-joint-centre regressions (Harrington et al. 2007 and Davis et al. 1991), the Plug-in-Gait
// "chord" construction for joints seen through one lateral marker, and orthonormal frames from an
// axis plus a hint vector. All lengths in mm.
#pragma once
#include <Eigen/Core>

namespace choreo::motion {

enum class HipRegression { Harrington, Davis };

struct BodyOptions {
  HipRegression hip = HipRegression::Harrington;
  double marker_radius = 7.0;    // 14 mm Vicon markers
  double knee_width = 100.0;     // not measured in this dataset: adult defaults
  double ankle_width = 70.0;
  double elbow_width = 70.0;
  double shoulder_drop = 50.0;   // shoulder centre below the acromion marker (marker radius included)
};

// Hip joint centre of one side in the pelvis frame (origin mid-ASIS, x forward, y left, z up).
// side = +1 left, -1 right.
// Harrington: from pelvis width PW (ASIS-ASIS) and depth PD (mid-ASIS to mid-PSIS):
//   x = -0.24 PD - 9.9,  y = side (0.33 PW + 7.3),  z = -0.30 PW - 10.9.
Eigen::Vector3d hip_centre_harrington(double pelvis_width, double pelvis_depth, int side);
// Davis: from leg length L and the ASIS distance, theta = 28.4 deg, beta = 18 deg,
//   C = 0.115 L - 15.3, aa = ASIS distance / 2, X_dis = 0.1288 L - 48.56, r = marker radius,
//   x = C cos(theta) sin(beta) - (X_dis + r) cos(beta),  y = side (aa - C sin(theta)),
//   z = -C cos(theta) cos(beta) - (X_dis + r) sin(beta).
Eigen::Vector3d hip_centre_davis(double leg_length, double asis_distance, double marker_radius, int side);

// The joint centre J seen through lateral marker M at distance `offset`, with the proximal joint P
// and a third marker W fixing the plane: J lies in plane (P, W, M), |J - M| = offset and the angle
// P-J-M is 90 degrees. `toward_w` picks the solution on W's side of line P-M (else the other one).
// Returns false if the points are degenerate (collinear or P too close to M).
bool chord_joint(const Eigen::Vector3d& P, const Eigen::Vector3d& W, const Eigen::Vector3d& M, double offset,
                 bool toward_w, Eigen::Vector3d& J);

// Rotation whose column `primary` (0 x, 1 y, 2 z) is a/|a| and column `secondary` is the part of
// hint orthogonal to it; the third completes a right-handed frame. False if degenerate.
bool frame_from_axes(int primary, const Eigen::Vector3d& a, int secondary, const Eigen::Vector3d& hint, Eigen::Matrix3d& R);

}  // namespace choreo::motion
