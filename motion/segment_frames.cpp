// Segment frames from markers: see segment_frames.h.
#include "motion/segment_frames.h"

#include "motion/body_model.h"
#include "motion/skeleton.h"

namespace choreo::motion {
namespace {

Eigen::Vector3d mid(const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return 0.5 * (a + b); }

// How one segment's frame is built in one frame of capture.
struct Axes { int primary; Eigen::Vector3d a; int secondary; Eigen::Vector3d hint; };

}  // namespace

std::vector<Eigen::Quaterniond> compute_segment_frames(const MarkerData& m, const JointCentres& jc) {
  const int F = m.frames;
  std::vector<Eigen::Quaterniond> out(static_cast<size_t>(F) * kJointCount, Eigen::Quaterniond::Identity());
  Eigen::Matrix3d previous[kJointCount];
  for (auto& R : previous) R.setIdentity();
  for (int f = 0; f < F; ++f) {
    auto J = [&](int j) { return jc.at(f, j); };
    auto M = [&](int k) { return m.at(f, k); };
    const Eigen::Vector3d asis = mid(M(LFWT), M(RFWT)), psis = mid(M(LBWT), M(RBWT));
    const Eigen::Vector3d pelvis_left = mid(M(LFWT), M(LBWT)) - mid(M(RFWT), M(RBWT));
    const Eigen::Vector3d pelvis_fwd = asis - psis;
    const Eigen::Vector3d thorax_fwd = mid(M(CLAV), M(STRN)) - mid(M(C7), M(T10));
    const Eigen::Vector3d head_fwd = mid(M(LFHD), M(RFHD)) - mid(M(LBHD), M(RBHD));
    const Eigen::Vector3d head_left = mid(M(LFHD), M(LBHD)) - mid(M(RFHD), M(RBHD));
    const Eigen::Vector3d up = thorax_up(m, f);

    Axes ax[kJointCount];
    ax[kHips] = {1, pelvis_left, 0, pelvis_fwd};
    ax[kSpine] = {2, J(kChest) - J(kSpine), 0, pelvis_fwd.normalized() + thorax_fwd.normalized()};
    ax[kChest] = {2, J(kNeck) - J(kChest), 0, thorax_fwd};
    ax[kNeck] = {2, J(kHead) - J(kNeck), 0, head_fwd};
    ax[kHead] = {0, head_fwd, 1, head_left};
    struct Arm { int clav, upper, fore, hand, elb, wra, wrb, fin; double side; };
    const Arm arms[2] = {{kLClavicle, kLUpperArm, kLForearm, kLHand, LELB, LWRA, LWRB, LFIN, 1.0},
                         {kRClavicle, kRUpperArm, kRForearm, kRHand, RELB, RWRA, RWRB, RFIN, -1.0}};
    for (const Arm& a : arms) {
      ax[a.clav] = {1, a.side * (J(a.upper) - J(a.clav)), 2, up};
      ax[a.upper] = {1, a.side * (J(a.fore) - J(a.upper)), 2, M(a.elb) - J(a.fore)};
      ax[a.fore] = {1, a.side * (J(a.hand) - J(a.fore)), 2, M(a.wra) - M(a.wrb)};
      ax[a.hand] = {1, a.side * (M(a.fin) - J(a.hand)), 2, M(a.wra) - M(a.wrb)};
    }
    struct Leg { int thigh, shank, foot, toe, kne, ank, hee, toem, mt5; double side; };
    const Leg legs[2] = {{kLThigh, kLShank, kLFoot, kLToe, LKNE, LANK, LHEE, LTOE, LMT5, 1.0},
                         {kRThigh, kRShank, kRFoot, kRToe, RKNE, RANK, RHEE, RTOE, RMT5, -1.0}};
    for (const Leg& l : legs) {
      ax[l.thigh] = {2, J(l.thigh) - J(l.shank), 1, l.side * (M(l.kne) - J(l.shank))};
      ax[l.shank] = {2, J(l.shank) - J(l.foot), 1, l.side * (M(l.ank) - J(l.foot))};
      ax[l.foot] = {0, M(l.toem) - M(l.hee), 1, l.side * (M(l.mt5) - M(l.toem))};
      ax[l.toe] = ax[l.foot];  // no marker past the metatarsal heads: the toe moves with the foot
    }
    for (int j = 0; j < kJointCount; ++j) {
      Eigen::Matrix3d R;
      if (!frame_from_axes(ax[j].primary, ax[j].a, ax[j].secondary, ax[j].hint, R) &&
          !frame_from_axes(ax[j].primary, ax[j].a, ax[j].secondary, previous[j].col(ax[j].secondary), R))
        R = previous[j];
      previous[j] = R;
      out[static_cast<size_t>(f) * kJointCount + static_cast<size_t>(j)] = Eigen::Quaterniond(R).normalized();
    }
  }
  return out;
}

}  // namespace choreo::motion
