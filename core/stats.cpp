// Gaussian statistics and the Fréchet distance: see stats.h.
#include "core/stats.h"

#include <algorithm>
#include <cmath>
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
// Symmetric eigendecomposition by cyclic Jacobi rotations, in plain loops: D is small (tens), and
// Eigen's eigensolver templates cost a minute and a half of compile time per build under the
// sanitizers. a [n·n] row-major symmetric, overwritten; returns the eigenvalues; v (if given)
// receives the eigenvectors as columns, so that A = V diag(λ) Vᵀ.
std::vector<double> jacobi_eigen(std::vector<double> a, int n, std::vector<double>* v) {
  auto at = [n](int i, int j) { return static_cast<size_t>(i) * static_cast<size_t>(n) + static_cast<size_t>(j); };
  if (v) {
    v->assign(static_cast<size_t>(n) * static_cast<size_t>(n), 0.0);
    for (int i = 0; i < n; ++i) (*v)[at(i, i)] = 1.0;
  }
  for (int sweep = 0; sweep < 64; ++sweep) {
    double off = 0, total = 0;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) (i == j ? total : off) += a[at(i, j)] * a[at(i, j)];
    total += off;
    if (off <= 1e-30 * total) break;  // off-diagonal mass at round-off level
    for (int p = 0; p < n; ++p)
      for (int q = p + 1; q < n; ++q) {
        const double apq = a[at(p, q)];
        if (apq == 0) continue;
        // The rotation in the (p, q) plane that zeroes a_pq; t = tan φ, the smaller root of
        // t² + 2θt − 1 = 0 (the smaller angle keeps the sweep stable).
        const double theta = (a[at(q, q)] - a[at(p, p)]) / (2 * apq);
        const double t = std::abs(theta) > 1e150 ? 0.5 / theta
                                                 : (theta >= 0 ? 1.0 : -1.0) / (std::abs(theta) + std::sqrt(theta * theta + 1));
        const double c = 1 / std::sqrt(t * t + 1), s = t * c;
        for (int k = 0; k < n; ++k) {  // A J: columns p and q
          const double kp = a[at(k, p)], kq = a[at(k, q)];
          a[at(k, p)] = c * kp - s * kq;
          a[at(k, q)] = s * kp + c * kq;
        }
        for (int k = 0; k < n; ++k) {  // Jᵀ (A J): rows p and q
          const double pk = a[at(p, k)], qk = a[at(q, k)];
          a[at(p, k)] = c * pk - s * qk;
          a[at(q, k)] = s * pk + c * qk;
        }
        if (v)
          for (int k = 0; k < n; ++k) {  // V J
            const double kp = (*v)[at(k, p)], kq = (*v)[at(k, q)];
            (*v)[at(k, p)] = c * kp - s * kq;
            (*v)[at(k, q)] = s * kp + c * kq;
          }
      }
  }
  std::vector<double> lambda(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) lambda[static_cast<size_t>(i)] = a[at(i, i)];
  return lambda;
}

std::vector<double> row_major(const Eigen::MatrixXd& m) {
  const int n = static_cast<int>(m.rows());
  std::vector<double> r(static_cast<size_t>(n) * static_cast<size_t>(n));
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) r[static_cast<size_t>(i * n + j)] = m(i, j);
  return r;
}

// c = a b for n×n row-major matrices.
std::vector<double> matmul(const std::vector<double>& a, const std::vector<double>& b, int n) {
  std::vector<double> c(static_cast<size_t>(n) * static_cast<size_t>(n), 0.0);
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < n; ++k) {
      const double aik = a[static_cast<size_t>(i * n + k)];
      for (int j = 0; j < n; ++j) c[static_cast<size_t>(i * n + j)] += aik * b[static_cast<size_t>(k * n + j)];
    }
  return c;
}

// The symmetric square root V diag(√max(λ, 0)) Vᵀ of a symmetric PSD matrix.
std::vector<double> sqrt_psd(const std::vector<double>& m, int n) {
  std::vector<double> v;
  const std::vector<double> lambda = jacobi_eigen(m, n, &v);
  std::vector<double> r(static_cast<size_t>(n) * static_cast<size_t>(n), 0.0);
  for (int k = 0; k < n; ++k) {
    const double root = std::sqrt(std::max(lambda[static_cast<size_t>(k)], 0.0));
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        r[static_cast<size_t>(i * n + j)] += v[static_cast<size_t>(i * n + k)] * root * v[static_cast<size_t>(j * n + k)];
  }
  return r;
}
}  // namespace

double frechet_distance(const GaussianStats& a, const GaussianStats& b) {
  if (a.mean.size() != b.mean.size() || a.mean.size() == 0)
    throw std::invalid_argument("frechet_distance: the two feature sets differ in dimension");
  const int n = static_cast<int>(a.mean.size());
  const std::vector<double> ra = sqrt_psd(row_major(a.cov), n);
  std::vector<double> inner = matmul(matmul(ra, row_major(b.cov), n), ra, n);
  for (int i = 0; i < n; ++i)  // symmetric up to round-off: make it exactly so
    for (int j = i + 1; j < n; ++j) {
      const double m = 0.5 * (inner[static_cast<size_t>(i * n + j)] + inner[static_cast<size_t>(j * n + i)]);
      inner[static_cast<size_t>(i * n + j)] = inner[static_cast<size_t>(j * n + i)] = m;
    }
  double tr_sqrt = 0;
  for (double l : jacobi_eigen(inner, n, nullptr)) tr_sqrt += std::sqrt(std::max(l, 0.0));
  return (a.mean - b.mean).squaredNorm() + a.cov.trace() + b.cov.trace() - 2 * tr_sqrt;
}

}  // namespace choreo
