// Marker-derived joint centres for the 21-joint dance skeleton (skeleton.h's Joint order), frame by
// frame. Hips from the four pelvis markers by regression (body_model.h), knees, ankles and elbows by
// the chord construction, wrists from the wrist-bar pair, shoulders below the acromion markers,
// spine points a fixed fraction between back and front torso markers, head at the centre of the
// four head markers, toes at the toe (2nd metatarsal head) markers.
//
// Dims: F frames, J = kJointCount joints. mm, lab frame (Z up).
#pragma once
#include <vector>

#include <Eigen/Core>

#include "motion/body_model.h"
#include "motion/markers.h"

namespace choreo::motion {

struct JointCentres {
  int frames = 0;
  std::vector<Eigen::Vector3d> pos;     // [F*J]
  std::vector<Eigen::Vector3d> finger;  // [F*2] hand end targets (LFIN, RFIN): left, right
  // Per-capture pelvis constants used by the hip regression.
  double pelvis_width = 0, pelvis_depth = 0, leg_length = 0;
  Eigen::Vector3d hip_local[2];  // left, right hip centre in the pelvis frame
  const Eigen::Vector3d& at(int f, int j) const;
};

// The pelvis frame at frame f (origin mid-ASIS, x forward, y left, z up) as rotation + origin.
void pelvis_frame(const MarkerData& m, int f, Eigen::Matrix3d& R, Eigen::Vector3d& origin);
// Thorax "up" axis (mid C7/CLAV minus mid T10/STRN, normalised) at frame f.
Eigen::Vector3d thorax_up(const MarkerData& m, int f);

JointCentres compute_joint_centres(const MarkerData& m, const BodyOptions& opt = {});

}  // namespace choreo::motion
