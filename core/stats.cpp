// Gaussian statistics and the Fréchet distance: see stats.h.
#include "core/stats.h"

#include <Eigen/Eigenvalues>
#include <stdexcept>
#include <string>

namespace choreo {

GaussianStats gaussian_stats(const std::vector<float>& x, int D) {
  if (D <= 0 || x.empty() || x.size() % static_cast<size_t>(D) != 0)
    throw std::invalid_argument("gaussian_stats: " + std::to_string(x.size()) + " values are not a whole number of " +
                                std::to_string(D) + "-d samples");
  const long N = static_cast<long>(x.size() / static_cast<size_t>(D));
  GaussianStats s;
  s.count = N;
  s.mean = Eigen::VectorXd::Zero(D);
  for (long n = 0; n < N; ++n)
    for (int d = 0; d < D; ++d) s.mean[d] += x[static_cast<size_t>(n * D + d)];
  s.mean /= static_cast<double>(N);
  s.cov = Eigen::MatrixXd::Zero(D, D);
  Eigen::VectorXd c(D);
  for (long n = 0; n < N; ++n) {  // two passes: centred before the products, no cancellation
    for (int d = 0; d < D; ++d) c[d] = x[static_cast<size_t>(n * D + d)] - s.mean[d];
    s.cov.noalias() += c * c.transpose();
  }
  if (N > 1) s.cov /= static_cast<double>(N - 1);
  return s;
}

namespace {
Eigen::MatrixXd sqrt_psd(const Eigen::MatrixXd& m) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(m);
  const Eigen::VectorXd r = es.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  return es.eigenvectors() * r.asDiagonal() * es.eigenvectors().transpose();
}
}  // namespace

double frechet_distance(const GaussianStats& a, const GaussianStats& b) {
  if (a.mean.size() != b.mean.size() || a.mean.size() == 0)
    throw std::invalid_argument("frechet_distance: the two feature sets differ in dimension");
  const Eigen::MatrixXd ra = sqrt_psd(a.cov);
  const Eigen::MatrixXd inner = ra * b.cov * ra;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (inner + inner.transpose()), Eigen::EigenvaluesOnly);
  const double tr_sqrt = es.eigenvalues().cwiseMax(0.0).cwiseSqrt().sum();
  return (a.mean - b.mean).squaredNorm() + a.cov.trace() + b.cov.trace() - 2 * tr_sqrt;
}

}  // namespace choreo
