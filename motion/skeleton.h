// Skeletons and motions: a joint hierarchy with constant offsets (bone vectors), and per-frame local
// joint rotations plus the root position. Forward kinematics turns a motion into global joint
// positions. Also the fixed 21-joint hierarchy the C3D solver produces.
//
// Conventions: right-handed world, Z up, millimetres (the capture's lab frame). Quaternions are
// Eigen (w, x, y, z) unit quaternions; rot(f, 0) is the root's global orientation, rot(f, j>0) the
// rotation of joint j relative to its parent. A child's global position is
//   p_child = p_parent + R_parent_global * offset_child.
// Dims: F = frames, J = joints.
#pragma once
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace choreo::motion {

struct Skeleton {
  std::vector<std::string> names;        // [J]
  std::vector<int> parents;              // [J] -1 for the root (joint 0); parents[j] < j
  std::vector<Eigen::Vector3d> offsets;  // [J] mm, in the parent's frame (root: zero)
  std::vector<Eigen::Vector3d> end_sites;  // [J] mm in the joint's frame; zero = no end site

  int size() const { return static_cast<int>(names.size()); }
  int find(const std::string& name) const;  // -1 if absent
  std::vector<int> children(int j) const;
  void check() const;  // throws std::invalid_argument if the arrays disagree or parents are not topological
};

struct Motion {
  Skeleton skeleton;
  double fps = 80;
  std::vector<Eigen::Vector3d> root_pos;   // [F] mm
  std::vector<Eigen::Quaterniond> rot;     // [F*J]

  int frames() const { return static_cast<int>(root_pos.size()); }
  int joints() const { return skeleton.size(); }
  Eigen::Quaterniond& q(int f, int j) { return rot[static_cast<size_t>(f) * skeleton.names.size() + j]; }
  const Eigen::Quaterniond& q(int f, int j) const { return rot[static_cast<size_t>(f) * skeleton.names.size() + j]; }
  void resize(int frames);  // keeps the skeleton; rotations set to identity where new
  Motion slice(int first, int count) const;
};

// Global joint positions (mm) of frame f: [J].
std::vector<Eigen::Vector3d> forward_kinematics(const Motion& m, int f);
// Global joint rotations of frame f: [J].
std::vector<Eigen::Quaterniond> global_rotations(const Motion& m, int f);
// All frames: [F*J] positions.
std::vector<Eigen::Vector3d> forward_kinematics_all(const Motion& m);

// The solver's fixed hierarchy (21 joints): root = Hips; Spine, Chest, Neck, Head; Left/Right
// Clavicle, UpperArm, Forearm, Hand; Left/Right Thigh, Shank, Foot, Toe. Offsets are left zero.
enum Joint : int {
  kHips, kSpine, kChest, kNeck, kHead,
  kLClavicle, kLUpperArm, kLForearm, kLHand,
  kRClavicle, kRUpperArm, kRForearm, kRHand,
  kLThigh, kLShank, kLFoot, kLToe,
  kRThigh, kRShank, kRFoot, kRToe, kJointCount
};
Skeleton dance_skeleton_topology();
// Bone (joint-to-parent) pairs excluding the root, in joint order: (j, parent).
std::vector<std::pair<int, int>> bones(const Skeleton& s);

}  // namespace choreo::motion
