// Skeleton, Motion and forward kinematics: see skeleton.h.
#include "motion/skeleton.h"

#include <stdexcept>

namespace choreo::motion {

int Skeleton::find(const std::string& name) const {
  for (int j = 0; j < size(); ++j)
    if (names[static_cast<size_t>(j)] == name) return j;
  return -1;
}

std::vector<int> Skeleton::children(int j) const {
  std::vector<int> c;
  for (int k = 0; k < size(); ++k)
    if (parents[static_cast<size_t>(k)] == j) c.push_back(k);
  return c;
}

void Skeleton::check() const {
  const size_t n = names.size();
  if (n == 0) throw std::invalid_argument("skeleton has no joints");
  if (parents.size() != n || offsets.size() != n || end_sites.size() != n)
    throw std::invalid_argument("skeleton arrays disagree in length");
  if (parents[0] != -1) throw std::invalid_argument("skeleton joint 0 must be the root");
  for (size_t j = 1; j < n; ++j)
    if (parents[j] < 0 || parents[j] >= static_cast<int>(j))
      throw std::invalid_argument("skeleton joint " + names[j] + " has a parent that does not precede it");
}

void Motion::resize(int frames) {
  root_pos.resize(static_cast<size_t>(frames), Eigen::Vector3d::Zero());
  rot.resize(static_cast<size_t>(frames) * skeleton.names.size(), Eigen::Quaterniond::Identity());
}

Motion Motion::slice(int first, int count) const {
  if (first < 0 || count < 0 || first + count > frames()) throw std::out_of_range("Motion::slice out of range");
  Motion m;
  m.skeleton = skeleton;
  m.fps = fps;
  m.root_pos.assign(root_pos.begin() + first, root_pos.begin() + first + count);
  const size_t J = skeleton.names.size();
  m.rot.assign(rot.begin() + static_cast<long>(first * J), rot.begin() + static_cast<long>((first + count) * J));
  return m;
}

std::vector<Eigen::Quaterniond> global_rotations(const Motion& m, int f) {
  const int J = m.joints();
  std::vector<Eigen::Quaterniond> g(static_cast<size_t>(J));
  for (int j = 0; j < J; ++j) {
    const int p = m.skeleton.parents[static_cast<size_t>(j)];
    g[static_cast<size_t>(j)] = p < 0 ? m.q(f, j) : g[static_cast<size_t>(p)] * m.q(f, j);
  }
  return g;
}

std::vector<Eigen::Vector3d> forward_kinematics(const Motion& m, int f) {
  const int J = m.joints();
  const auto g = global_rotations(m, f);
  std::vector<Eigen::Vector3d> p(static_cast<size_t>(J));
  for (int j = 0; j < J; ++j) {
    const int par = m.skeleton.parents[static_cast<size_t>(j)];
    p[static_cast<size_t>(j)] = par < 0 ? m.root_pos[static_cast<size_t>(f)]
                                        : Eigen::Vector3d(p[static_cast<size_t>(par)] + g[static_cast<size_t>(par)] * m.skeleton.offsets[static_cast<size_t>(j)]);
  }
  return p;
}

std::vector<Eigen::Vector3d> forward_kinematics_all(const Motion& m) {
  std::vector<Eigen::Vector3d> out;
  out.reserve(static_cast<size_t>(m.frames()) * static_cast<size_t>(m.joints()));
  for (int f = 0; f < m.frames(); ++f)
    for (const auto& p : forward_kinematics(m, f)) out.push_back(p);
  return out;
}

Skeleton dance_skeleton_topology() {
  Skeleton s;
  s.names = {"Hips", "Spine", "Chest", "Neck", "Head",
             "LeftClavicle", "LeftUpperArm", "LeftForearm", "LeftHand",
             "RightClavicle", "RightUpperArm", "RightForearm", "RightHand",
             "LeftThigh", "LeftShank", "LeftFoot", "LeftToe",
             "RightThigh", "RightShank", "RightFoot", "RightToe"};
  s.parents = {-1, kHips, kSpine, kChest, kNeck,
               kChest, kLClavicle, kLUpperArm, kLForearm,
               kChest, kRClavicle, kRUpperArm, kRForearm,
               kHips, kLThigh, kLShank, kLFoot,
               kHips, kRThigh, kRShank, kRFoot};
  s.offsets.assign(kJointCount, Eigen::Vector3d::Zero());
  s.end_sites.assign(kJointCount, Eigen::Vector3d::Zero());
  return s;
}

std::vector<std::pair<int, int>> bones(const Skeleton& s) {
  std::vector<std::pair<int, int>> b;
  for (int j = 1; j < s.size(); ++j) b.emplace_back(j, s.parents[static_cast<size_t>(j)]);
  return b;
}

}  // namespace choreo::motion
