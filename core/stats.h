// Gaussian statistics of feature sets and the Fréchet distance between two Gaussians, the measure
// behind FID (Heusel et al. 2017): d^2 = |mu_a - mu_b|^2 + tr(S_a + S_b - 2 (S_a S_b)^{1/2}).
// Computed in double precision. Dims: N samples, D features.
#pragma once
#include <vector>

#include <Eigen/Core>

namespace choreo {

struct GaussianStats {
  Eigen::VectorXd mean;  // [D]
  Eigen::MatrixXd cov;   // [D, D], the unbiased (N - 1) estimate; zero for N = 1
  long count = 0;
};

// Statistics of `samples` (row-major [N, D]). Throws std::invalid_argument for N = 0 or a ragged size.
GaussianStats gaussian_stats(const std::vector<float>& samples, int dims);

// Fréchet distance (squared, as FID reports it) between two Gaussians of the same dimension.
// tr (S_a S_b)^{1/2} is taken as tr (S_a^{1/2} S_b S_a^{1/2})^{1/2}, which is symmetric, so both
// square roots come from a symmetric eigendecomposition; eigenvalues below zero (round-off) count
// as zero.
double frechet_distance(const GaussianStats& a, const GaussianStats& b);

}  // namespace choreo
