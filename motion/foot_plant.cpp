// Foot planting by two-bone IK: see foot_plant.h.
#include "motion/foot_plant.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace choreo::motion {

using Eigen::AngleAxisd;
using Eigen::Quaterniond;
using Eigen::Vector3d;

void two_bone_ik(Motion& m, int f, int upper, int mid, int end, const Vector3d& target, const Quaterniond& end_rotation) {
  const Skeleton& s = m.skeleton;
  if (s.parents[static_cast<size_t>(mid)] != upper || s.parents[static_cast<size_t>(end)] != mid)
    throw std::invalid_argument("two_bone_ik: the joints are not a parent-child chain");
  const auto P = forward_kinematics(m, f);
  const auto G = global_rotations(m, f);
  const Vector3d H = P[static_cast<size_t>(upper)], K = P[static_cast<size_t>(mid)], A = P[static_cast<size_t>(end)];
  const double l1 = (K - H).norm(), l2 = (A - K).norm();
  if (l1 < 1e-9 || l2 < 1e-9) return;  // a zero-length bone has no knee to bend
  const double d = std::clamp((target - H).norm(), std::abs(l1 - l2) + 1e-3 * (l1 + l2), (l1 + l2) * (1 - 1e-4));
  // The knee: bend (about the plane of thigh and shank) to the angle whose chord is d.
  const Vector3d u = (H - K) / l1, v = (A - K) / l2;
  const double now = std::acos(std::clamp(u.dot(v), -1.0, 1.0));
  const double want = std::acos(std::clamp((l1 * l1 + l2 * l2 - d * d) / (2 * l1 * l2), -1.0, 1.0));
  Vector3d axis = v.cross(u);
  if (axis.norm() < 1e-6) {
    // A straight leg has no bending plane: bend about the hips' lateral axis, the knee forward
    // (the ankle moves backward along the root's facing direction, its +x).
    const int root = 0;
    axis = (G[static_cast<size_t>(root)] * Vector3d::UnitX()).cross(v);
    if (axis.norm() < 1e-6) axis = Vector3d::UnitY();
  }
  axis.normalize();
  const Quaterniond knee(AngleAxisd(now - want, axis));  // a positive angle turns v toward u
  const Quaterniond mid_global = knee * G[static_cast<size_t>(mid)];
  m.q(f, mid) = (G[static_cast<size_t>(upper)].conjugate() * mid_global).normalized();
  // The hip: turn the whole leg so that the ankle points at the target.
  const Vector3d bent = K + knee * (A - K);
  const Quaterniond hip = Quaterniond::FromTwoVectors(bent - H, target - H);
  const int parent = s.parents[static_cast<size_t>(upper)];
  const Quaterniond parent_global = parent >= 0 ? G[static_cast<size_t>(parent)] : Quaterniond::Identity();
  m.q(f, upper) = (parent_global.conjugate() * hip * G[static_cast<size_t>(upper)]).normalized();
  m.q(f, end) = ((hip * mid_global).conjugate() * end_rotation).normalized();
}

namespace {

struct Run {
  int first, last;      // planted frames, inclusive
  Vector3d ankle;       // the anchor's ankle position (mm; its height is not used)
  Quaterniond rotation; // the anchor's foot global rotation
};

}  // namespace

std::vector<double> ankle_floor_levels(const Motion& m) {
  ContactOptions ankles;
  ankles.joints = {"LeftFoot", "RightFoot"};
  return floor_levels(m, ankles);
}

int plant_feet(Motion& m, int first, int last, const std::vector<double>& floor_mm, const FootPlantOptions& opt) {
  if (first < 1 || last < first || last + 1 >= m.frames())
    throw std::invalid_argument("plant_feet: frames " + std::to_string(first) + ".." + std::to_string(last) +
                                " need a context frame on each side of a " + std::to_string(m.frames()) + "-frame motion");
  if (floor_mm.size() != 2) throw std::invalid_argument("plant_feet: one floor level per foot (LeftFoot, RightFoot) is needed");
  const Skeleton& s = m.skeleton;
  const char* sides[2] = {"Left", "Right"};
  int held = 0;
  // Every decision is taken on the motion as given, before any leg is moved: its joint positions
  // and global rotations over [first − 1, last + 1], computed once for both legs.
  std::vector<std::vector<Vector3d>> P;
  std::vector<std::vector<Quaterniond>> R;
  for (int f = first - 1; f <= last + 1; ++f) P.push_back(forward_kinematics(m, f)), R.push_back(global_rotations(m, f));
  auto frame = [&](int f) { return static_cast<size_t>(f - first + 1); };
  for (int k = 0; k < 2; ++k) {
    const std::string side = sides[k];
    const int thigh = s.find(side + "Thigh"), shank = s.find(side + "Shank"), foot = s.find(side + "Foot");
    if (thigh < 0 || shank < 0 || foot < 0)
      throw std::invalid_argument("plant_feet: the skeleton has no " + side + "Thigh/Shank/Foot chain");
    auto at = [&](int f) -> const Vector3d& { return P[frame(f)][static_cast<size_t>(foot)]; };  // the ankle
    auto rotation = [&](int f) -> const Quaterniond& { return R[frame(f)][static_cast<size_t>(foot)]; };
    auto horizontal = [](const Vector3d& a, const Vector3d& b) { return std::hypot(a.x() - b.x(), a.y() - b.y()); };
    std::vector<bool> planted;
    for (int f = first; f <= last; ++f)
      planted.push_back(at(f).z() <= floor_mm[static_cast<size_t>(k)] + opt.height_mm &&
                        horizontal(at(f + 1), at(f - 1)) * 0.5 * m.fps <= opt.plant_speed_mm_s);
    std::vector<Run> runs;
    for (int f = first; f <= last;) {
      if (!planted[static_cast<size_t>(f - first)]) {
        ++f;
        continue;
      }
      Run r{f, f, {}, {}};
      while (r.last + 1 <= last && planted[static_cast<size_t>(r.last + 1 - first)]) r.last++;
      f = r.last + 1;
      if (r.last - r.first + 1 < opt.min_frames) continue;
      const bool at_start = r.first == first, at_end = r.last == last;
      if (at_start && at_end && horizontal(at(first - 1), at(last + 1)) > opt.height_mm) continue;
      const int anchor = at_start ? first - 1 : at_end ? last + 1 : (r.first + r.last) / 2;
      r.ankle = at(anchor);
      r.rotation = rotation(anchor);
      runs.push_back(r);
    }
    held += static_cast<int>(runs.size());
    for (int f = first; f <= last; ++f) {
      double w = 0;
      const Run* by = nullptr;
      for (const Run& r : runs) {
        const int outside = f < r.first ? r.first - f : f > r.last ? f - r.last : 0;
        const double wr = 1.0 - double(outside) / (opt.ramp + 1);
        if (wr > w) w = wr, by = &r;
      }
      if (!by) continue;
      Vector3d target = at(f);
      target.x() += w * (by->ankle.x() - target.x());
      target.y() += w * (by->ankle.y() - target.y());
      two_bone_ik(m, f, thigh, shank, foot, target, rotation(f).slerp(w, by->rotation));
    }
  }
  return held;
}

}  // namespace choreo::motion
