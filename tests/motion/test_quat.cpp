// Quaternion helpers: Euler orders, continuity, slerp, geodesic, quantisation.
#include <catch2/catch.hpp>

#include <random>

#include "motion/quat.h"

using namespace choreo::motion;

namespace {
Eigen::Quaterniond random_quat(std::mt19937& rng) {
  std::normal_distribution<double> n;
  return Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized();
}
}  // namespace

TEST_CASE("quat: Euler angles round-trip in all six orders") {
  std::mt19937 rng(3);
  for (const char* order : {"XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"})
    for (int k = 0; k < 200; ++k) {
      const Eigen::Quaterniond q = random_quat(rng);
      const Eigen::Vector3d e = to_euler(q, order);
      CHECK(std::abs(e[1]) <= M_PI / 2 + 1e-9);
      CHECK(geodesic(from_euler(e, order), q) < 1e-9);
      const Eigen::Vector3d near = to_euler_near(q, order, Eigen::Vector3d(7, -7, 13));
      CHECK(geodesic(from_euler(near, order), q) < 1e-9);
    }
  // The order is the BVH one: R = R_Z(a) R_X(b) R_Y(c).
  const Eigen::Quaterniond q = from_euler(Eigen::Vector3d(0.3, 0.2, 0.1), "ZXY");
  const Eigen::Quaterniond ref = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX()) *
                                 Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitY());
  CHECK(geodesic(q, ref) < 1e-12);
  CHECK_THROWS(from_euler(Eigen::Vector3d::Zero(), "XXY"));
}

TEST_CASE("quat: to_euler_near keeps a spinning joint's curve continuous") {
  Eigen::Vector3d prev = Eigen::Vector3d::Zero();
  for (int f = 0; f < 400; ++f) {
    const Eigen::Quaterniond q(Eigen::AngleAxisd(0.05 * f, Eigen::Vector3d::UnitZ()));
    const Eigen::Vector3d e = to_euler_near(q, "ZXY", prev);
    if (f > 0) CHECK((e - prev).norm() < 0.06);
    prev = e;
  }
  CHECK(prev[0] == Approx(0.05 * 399));  // unwrapped past 2 pi
}

TEST_CASE("quat: slerp, sign alignment and geodesic distance") {
  const Eigen::Quaterniond a = Eigen::Quaterniond::Identity();
  const Eigen::Quaterniond b(Eigen::AngleAxisd(1.2, Eigen::Vector3d::UnitY()));
  const Eigen::Quaterniond mid = slerp(a, b, 0.5);
  CHECK(geodesic(mid, Eigen::Quaterniond(Eigen::AngleAxisd(0.6, Eigen::Vector3d::UnitY()))) < 1e-12);
  const Eigen::Quaterniond nb(-b.w(), -b.x(), -b.y(), -b.z());
  CHECK(geodesic(slerp(a, nb, 0.5), mid) < 1e-12);  // shortest path whatever the sign
  CHECK(geodesic(a, nb) == Approx(1.2));
  CHECK(align_sign(nb, b).dot(b) > 0);
}

TEST_CASE("quat: 15-bit smallest-three quantisation stays within its error bound") {
  std::mt19937 rng(5);
  double worst = 0;
  for (int k = 0; k < 20000; ++k) {
    const Eigen::Quaterniond q = random_quat(rng);
    worst = std::max(worst, geodesic(q, dequantise_quat(quantise_quat(q, 15), 15)));
  }
  CHECK(worst < 5.0 / 32768.0);
  CHECK(worst > 0);  // it is lossy: the test can fail
}
