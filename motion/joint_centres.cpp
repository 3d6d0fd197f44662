// Joint centres from markers: see joint_centres.h.
#include "motion/joint_centres.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <stdexcept>

#include "motion/skeleton.h"

namespace choreo::motion {
namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

Eigen::Vector3d mid(const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return 0.5 * (a + b); }

}  // namespace

const Eigen::Vector3d& JointCentres::at(int f, int j) const { return pos[static_cast<size_t>(f) * kJointCount + j]; }

void pelvis_frame(const MarkerData& m, int f, Eigen::Matrix3d& R, Eigen::Vector3d& origin) {
  const Eigen::Vector3d asis = mid(m.at(f, LFWT), m.at(f, RFWT)), psis = mid(m.at(f, LBWT), m.at(f, RBWT));
  const Eigen::Vector3d left = mid(m.at(f, LFWT), m.at(f, LBWT)) - mid(m.at(f, RFWT), m.at(f, RBWT));
  origin = asis;
  if (!frame_from_axes(1, left, 0, asis - psis, R)) R.setIdentity();
}

Eigen::Vector3d thorax_up(const MarkerData& m, int f) {
  Eigen::Vector3d up = mid(m.at(f, C7), m.at(f, CLAV)) - mid(m.at(f, T10), m.at(f, STRN));
  const double n = up.norm();
  return n > 1e-9 ? Eigen::Vector3d(up / n) : Eigen::Vector3d::UnitZ();
}

JointCentres compute_joint_centres(const MarkerData& m, const BodyOptions& opt) {
  const int F = m.frames;
  JointCentres jc;
  jc.frames = F;
  jc.pos.assign(static_cast<size_t>(F) * kJointCount, Eigen::Vector3d::Zero());
  jc.finger.assign(static_cast<size_t>(F) * 2, Eigen::Vector3d::Zero());

  // Per-capture pelvis constants (medians over frames) so the hip centres are rigid in the pelvis.
  std::vector<double> pw, pd, ll;
  for (int f = 0; f < F; ++f) {
    pw.push_back((m.at(f, LFWT) - m.at(f, RFWT)).norm());
    pd.push_back((mid(m.at(f, LFWT), m.at(f, RFWT)) - mid(m.at(f, LBWT), m.at(f, RBWT))).norm());
    ll.push_back(0.5 * ((m.at(f, LFWT) - m.at(f, LANK)).norm() + (m.at(f, RFWT) - m.at(f, RANK)).norm()));
  }
  jc.pelvis_width = median(pw);
  jc.pelvis_depth = median(pd);
  // Standing leg length is the longest ASIS-malleolus distance, not the median over a dance.
  std::sort(ll.begin(), ll.end());
  jc.leg_length = ll[static_cast<size_t>(0.95 * (ll.size() - 1))];
  for (int s = 0; s < 2; ++s) {
    const int side = s == 0 ? 1 : -1;
    jc.hip_local[s] = opt.hip == HipRegression::Harrington
                          ? hip_centre_harrington(jc.pelvis_width, jc.pelvis_depth, side)
                          : hip_centre_davis(jc.leg_length, jc.pelvis_width, opt.marker_radius, side);
  }

  const double knee_off = opt.marker_radius + opt.knee_width / 2;
  const double ankle_off = opt.marker_radius + opt.ankle_width / 2;
  const double elbow_off = opt.marker_radius + opt.elbow_width / 2;
  Eigen::Vector3d last[kJointCount];
  for (auto& v : last) v.setZero();
  for (int f = 0; f < F; ++f) {
    Eigen::Vector3d* J = &jc.pos[static_cast<size_t>(f) * kJointCount];
    Eigen::Matrix3d Rp;
    Eigen::Vector3d o;
    pelvis_frame(m, f, Rp, o);
    const Eigen::Vector3d hip[2] = {o + Rp * jc.hip_local[0], o + Rp * jc.hip_local[1]};
    J[kHips] = mid(hip[0], hip[1]);
    const Eigen::Vector3d asis = mid(m.at(f, LFWT), m.at(f, RFWT)), psis = mid(m.at(f, LBWT), m.at(f, RBWT));
    J[kSpine] = psis + 0.3 * (asis - psis);
    J[kChest] = m.at(f, T10) + 0.3 * (m.at(f, STRN) - m.at(f, T10));
    J[kNeck] = m.at(f, C7) + 0.35 * (m.at(f, CLAV) - m.at(f, C7));
    J[kHead] = 0.25 * (m.at(f, LFHD) + m.at(f, RFHD) + m.at(f, LBHD) + m.at(f, RBHD));
    const Eigen::Vector3d up = thorax_up(m, f);
    struct Arm { int clav, upper, fore, hand, sho, elb, wra, wrb, fin; };
    const Arm arms[2] = {{kLClavicle, kLUpperArm, kLForearm, kLHand, LSHO, LELB, LWRA, LWRB, LFIN},
                         {kRClavicle, kRUpperArm, kRForearm, kRHand, RSHO, RELB, RWRA, RWRB, RFIN}};
    for (int s = 0; s < 2; ++s) {
      const Arm& a = arms[s];
      J[a.clav] = J[kNeck];
      J[a.upper] = m.at(f, a.sho) - opt.shoulder_drop * up;
      J[a.hand] = mid(m.at(f, a.wra), m.at(f, a.wrb));
      if (!chord_joint(J[a.upper], J[a.hand], m.at(f, a.elb), elbow_off, true, J[a.fore]))
        J[a.fore] = f > 0 ? Eigen::Vector3d(m.at(f, a.elb) + (last[a.fore] - m.at(f - 1, a.elb))) : m.at(f, a.elb);
      jc.finger[static_cast<size_t>(f) * 2 + s] = m.at(f, a.fin);
    }
    struct Leg { int thigh, shank, foot, toe, thi, kne, shn, ank, toem; };
    const Leg legs[2] = {{kLThigh, kLShank, kLFoot, kLToe, LTHI, LKNE, LSHN, LANK, LTOE},
                         {kRThigh, kRShank, kRFoot, kRToe, RTHI, RKNE, RSHN, RANK, RTOE}};
    for (int s = 0; s < 2; ++s) {
      const Leg& l = legs[s];
      J[l.thigh] = hip[s];
      if (!chord_joint(J[l.thigh], m.at(f, l.thi), m.at(f, l.kne), knee_off, false, J[l.shank]))
        J[l.shank] = f > 0 ? Eigen::Vector3d(m.at(f, l.kne) + (last[l.shank] - m.at(f - 1, l.kne))) : m.at(f, l.kne);
      if (!chord_joint(J[l.shank], m.at(f, l.shn), m.at(f, l.ank), ankle_off, false, J[l.foot]))
        J[l.foot] = f > 0 ? Eigen::Vector3d(m.at(f, l.ank) + (last[l.foot] - m.at(f - 1, l.ank))) : m.at(f, l.ank);
      J[l.toe] = m.at(f, l.toem);
    }
    for (int j = 0; j < kJointCount; ++j) last[j] = J[j];
  }
  return jc;
}

}  // namespace choreo::motion
