// Quaternion helpers: see quat.h.
#include "motion/quat.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace choreo::motion {

Eigen::Quaterniond align_sign(const Eigen::Quaterniond& q, const Eigen::Quaterniond& ref) {
  return q.dot(ref) < 0 ? Eigen::Quaterniond(-q.w(), -q.x(), -q.y(), -q.z()) : q;
}

Eigen::Quaterniond slerp(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b, double t) {
  const Eigen::Quaterniond bb = align_sign(b, a);
  const double d = std::clamp(a.dot(bb), -1.0, 1.0);
  if (d > 0.9995) {  // nearly equal: normalised lerp avoids dividing by sin(0)
    Eigen::Quaterniond r(a.coeffs() * (1 - t) + bb.coeffs() * t);
    return r.normalized();
  }
  const double th = std::acos(d), s = std::sin(th);
  Eigen::Quaterniond r(a.coeffs() * (std::sin((1 - t) * th) / s) + bb.coeffs() * (std::sin(t * th) / s));
  return r.normalized();
}

double geodesic(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  // 2 acos |<a, b>|, computed as 2 atan2(|v|, |w|) of a^-1 b: exact near zero, where acos is not.
  const Eigen::Quaterniond r = a.normalized().conjugate() * b.normalized();
  return 2 * std::atan2(r.vec().norm(), std::abs(r.w()));
}

namespace {
int axis_index(char c) {
  switch (c) {
    case 'X': case 'x': return 0;
    case 'Y': case 'y': return 1;
    case 'Z': case 'z': return 2;
  }
  throw std::invalid_argument(std::string("bad rotation axis '") + c + "'");
}
void check_order(const std::string& order) {
  if (order.size() != 3) throw std::invalid_argument("rotation order must name three axes: '" + order + "'");
  int seen = 0;
  for (char c : order) seen |= 1 << axis_index(c);
  if (seen != 7) throw std::invalid_argument("rotation order must use X, Y and Z once each: '" + order + "'");
}
}  // namespace

void from_euler_check(const std::string& order) { check_order(order); }

Eigen::Quaterniond from_euler(const Eigen::Vector3d& a, const std::string& order) {
  check_order(order);
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  for (int i = 0; i < 3; ++i) q = q * Eigen::Quaterniond(Eigen::AngleAxisd(a[i], Eigen::Vector3d::Unit(axis_index(order[static_cast<size_t>(i)]))));
  return q.normalized();
}

namespace {
double wrap_pi(double x) {
  x = std::fmod(x + M_PI, 2 * M_PI);
  if (x < 0) x += 2 * M_PI;
  return x - M_PI;
}
}  // namespace

Eigen::Vector3d to_euler(const Eigen::Quaterniond& q, const std::string& order) {
  check_order(order);
  // Eigen's eulerAngles(a0, a1, a2) gives R = R_a0 * R_a1 * R_a2 with a0 in [0, pi]. For three
  // distinct axes (a0 + pi, pi - a1, a2 + pi) is the same rotation: keep the one with |a1| <= pi/2.
  Eigen::Vector3d e = q.normalized().toRotationMatrix().eulerAngles(axis_index(order[0]), axis_index(order[1]), axis_index(order[2]));
  Eigen::Vector3d alt(e[0] + M_PI, M_PI - e[1], e[2] + M_PI);
  for (int i = 0; i < 3; ++i) { e[i] = wrap_pi(e[i]); alt[i] = wrap_pi(alt[i]); }
  return std::abs(alt[1]) < std::abs(e[1]) ? alt : e;
}

Eigen::Vector3d to_euler_near(const Eigen::Quaterniond& q, const std::string& order, const Eigen::Vector3d& previous) {
  const Eigen::Vector3d e = to_euler(q, order);
  const Eigen::Vector3d cands[2] = {e, Eigen::Vector3d(e[0] + M_PI, M_PI - e[1], e[2] + M_PI)};
  Eigen::Vector3d best = e;
  double best_d = 1e300;
  for (Eigen::Vector3d c : cands) {
    for (int i = 0; i < 3; ++i) c[i] = previous[i] + wrap_pi(c[i] - previous[i]);  // unwrap by 2 pi
    const double d = (c - previous).squaredNorm();
    if (d < best_d) { best_d = d; best = c; }
  }
  return best;
}

std::uint64_t quantise_quat(const Eigen::Quaterniond& qin, int bits) {
  if (bits < 2 || bits > 20) throw std::invalid_argument("quantise_quat: bits must be 2..20");
  Eigen::Quaterniond q = qin.normalized();
  double c[4] = {q.w(), q.x(), q.y(), q.z()};
  int big = 0;
  for (int i = 1; i < 4; ++i)
    if (std::abs(c[i]) > std::abs(c[big])) big = i;
  if (c[big] < 0)
    for (double& v : c) v = -v;
  const double lim = 1 / std::sqrt(2.0);
  const std::uint64_t maxv = (std::uint64_t{1} << bits) - 1;
  std::uint64_t code = static_cast<std::uint64_t>(big);
  int shift = 2;
  for (int i = 0; i < 4; ++i) {
    if (i == big) continue;
    const double u = (std::clamp(c[i], -lim, lim) + lim) / (2 * lim);
    code |= static_cast<std::uint64_t>(std::llround(u * static_cast<double>(maxv))) << shift;
    shift += bits;
  }
  return code;
}

Eigen::Quaterniond dequantise_quat(std::uint64_t code, int bits) {
  const double lim = 1 / std::sqrt(2.0);
  const std::uint64_t maxv = (std::uint64_t{1} << bits) - 1;
  const int big = static_cast<int>(code & 3);
  double c[4];
  double sum = 0;
  int shift = 2;
  for (int i = 0; i < 4; ++i) {
    if (i == big) continue;
    const double u = static_cast<double>((code >> shift) & maxv) / static_cast<double>(maxv);
    c[i] = u * 2 * lim - lim;
    sum += c[i] * c[i];
    shift += bits;
  }
  c[big] = std::sqrt(std::max(0.0, 1 - sum));
  return Eigen::Quaterniond(c[0], c[1], c[2], c[3]).normalized();
}

}  // namespace choreo::motion
