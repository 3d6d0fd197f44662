// Hip regressions, the chord construction and frames from axes: see body_model.h.
#include "motion/body_model.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace choreo::motion {

Eigen::Vector3d hip_centre_harrington(double pw, double pd, int side) {
  return {-0.24 * pd - 9.9, side * (0.33 * pw + 7.3), -0.30 * pw - 10.9};
}

Eigen::Vector3d hip_centre_davis(double L, double asis_distance, double r, int side) {
  const double theta = 0.5, beta = 0.314;  // 28.4 and 18 degrees, as in Davis et al. (1991)
  const double C = 0.115 * L - 15.3, aa = asis_distance / 2, xdis = 0.1288 * L - 48.56;
  return {C * std::cos(theta) * std::sin(beta) - (xdis + r) * std::cos(beta), side * (aa - C * std::sin(theta)),
          -C * std::cos(theta) * std::cos(beta) - (xdis + r) * std::sin(beta)};
}

bool chord_joint(const Eigen::Vector3d& P, const Eigen::Vector3d& W, const Eigen::Vector3d& M, double offset,
                 bool toward_w, Eigen::Vector3d& J) {
  const Eigen::Vector3d pm = P - M;
  const double len = pm.norm();
  if (len < 1e-6 || len <= offset) return false;
  const Eigen::Vector3d u = pm / len;
  Eigen::Vector3d w = W - M;
  Eigen::Vector3d v = w - w.dot(u) * u;
  const double vn = v.norm();
  if (vn < 1e-6 * std::max(1.0, w.norm())) return false;
  v /= vn;
  if (!toward_w) v = -v;
  // Right angle at J: J - M makes angle alpha with u where cos(alpha) = offset / |P - M|.
  const double c = offset / len, s = std::sqrt(std::max(0.0, 1 - c * c));
  J = M + offset * (c * u + s * v);
  return true;
}

bool frame_from_axes(int primary, const Eigen::Vector3d& a, int secondary, const Eigen::Vector3d& hint, Eigen::Matrix3d& R) {
  const double an = a.norm();
  if (an < 1e-9 || primary == secondary) return false;
  const Eigen::Vector3d e = a / an;
  Eigen::Vector3d s = hint - hint.dot(e) * e;
  const double sn = s.norm();
  if (sn < 1e-6 * std::max(1.0, hint.norm())) return false;
  s /= sn;
  R.col(primary) = e;
  R.col(secondary) = s;
  const int third = 3 - primary - secondary;
  R.col(third) = R.col((third + 1) % 3).cross(R.col((third + 2) % 3));
  return true;
}

}  // namespace choreo::motion
