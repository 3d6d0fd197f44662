// Gaussian statistics and the Fréchet distance (FID's formula) against closed forms.
#include <catch2/catch.hpp>

#include <cmath>

#include <Eigen/Geometry>

#include "core/rng.h"
#include "core/stats.h"

using namespace choreo;

namespace {
std::vector<float> gaussian_samples(int n, int d, std::uint64_t seed) {
  Generator g(seed);
  std::vector<float> x(static_cast<size_t>(n * d));
  for (float& v : x) v = static_cast<float>(g.normal());
  return x;
}
}  // namespace

TEST_CASE("stats: mean and unbiased covariance of a small set") {
  const GaussianStats s = gaussian_stats({1, 2, 3, 6, 5, 10}, 2);  // samples (1,2), (3,6), (5,10)
  CHECK(s.count == 3);
  CHECK(s.mean[0] == Approx(3));
  CHECK(s.mean[1] == Approx(6));
  CHECK(s.cov(0, 0) == Approx(4));   // ((-2)^2 + 0 + 2^2) / 2
  CHECK(s.cov(0, 1) == Approx(8));
  CHECK(s.cov(1, 1) == Approx(16));
  CHECK_THROWS(gaussian_stats({1, 2, 3}, 2));
  CHECK_THROWS(gaussian_stats({}, 2));
}

TEST_CASE("stats: the Frechet distance of a set to itself is zero, of a shifted copy the shift squared") {
  const int D = 8;
  const std::vector<float> x = gaussian_samples(2000, D, 3);
  const GaussianStats a = gaussian_stats(x, D);
  CHECK(frechet_distance(a, a) == Approx(0).margin(1e-9));
  std::vector<float> y = x;
  for (size_t i = 0; i < y.size(); ++i) y[i] += static_cast<float>(0.5 * static_cast<double>(i % D));  // shift (0, .5, 1, ...)
  double shift2 = 0;
  for (int d = 0; d < D; ++d) shift2 += 0.25 * d * d;
  CHECK(frechet_distance(a, gaussian_stats(y, D)) == Approx(shift2).epsilon(1e-4));
  // Two independent draws of one Gaussian are close, but not identical.
  const double fid_iid = frechet_distance(a, gaussian_stats(gaussian_samples(2000, D, 4), D));
  CHECK(fid_iid > 0);
  CHECK(fid_iid < 0.1);
}

TEST_CASE("stats: the Frechet distance matches the closed form for diagonal and rotated covariances") {
  GaussianStats a, b;
  a.mean = Eigen::Vector2d(0, 0);
  b.mean = Eigen::Vector2d(3, 0);
  a.cov = Eigen::Vector2d(1, 4).asDiagonal();
  b.cov = Eigen::Vector2d(4, 1).asDiagonal();
  // |d|^2 + tr(A + B) - 2 sum sqrt(a_i b_i) = 9 + 10 - 2 (2 + 2)
  CHECK(frechet_distance(a, b) == Approx(11));
  CHECK(frechet_distance(b, a) == Approx(11));
  // 1-d Gaussians: (m1 - m2)^2 + (s1 - s2)^2.
  GaussianStats c, e;
  c.mean = Eigen::VectorXd::Constant(1, 1.0);
  e.mean = Eigen::VectorXd::Constant(1, -1.0);
  c.cov = Eigen::MatrixXd::Constant(1, 1, 9.0);
  e.cov = Eigen::MatrixXd::Constant(1, 1, 1.0);
  CHECK(frechet_distance(c, e) == Approx(4 + 4));
  // Covariances that do not commute: rotating both spaces alike changes nothing, and the distance
  // is symmetric.
  const Eigen::Rotation2Dd r(0.7);
  GaussianStats p = a, q = b;
  q.cov = r.toRotationMatrix() * b.cov * r.toRotationMatrix().transpose();
  const double pq = frechet_distance(p, q);
  CHECK(pq == Approx(frechet_distance(q, p)));
  GaussianStats p2 = p, q2 = q;
  const Eigen::Matrix2d s = Eigen::Rotation2Dd(-1.1).toRotationMatrix();
  p2.cov = s * p.cov * s.transpose(), q2.cov = s * q.cov * s.transpose();
  p2.mean = s * p.mean, q2.mean = s * q.mean;
  CHECK(frechet_distance(p2, q2) == Approx(pq));
  CHECK(pq > 9);  // at least the mean term
  CHECK_THROWS(frechet_distance(a, c));
}
