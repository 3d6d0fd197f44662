// See root_ridge.h.
#include "apps/method/root_ridge.h"

#include <Eigen/Dense>
#include <cmath>
#include <stdexcept>

#include "apps/method/stage2.h"

namespace choreo::method {

using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

constexpr int kFolds = 5;  // captures go to folds in turn: capture c to fold c mod 5

// Sums over a set of windows, all that a ridge fit and its validation need (Dims: I inputs, O outputs).
struct Sums {
  double n = 0;
  VectorXd sx, sr;     // [I], [O]
  MatrixXd sxx, sxr;   // [I, I] (lower triangle while accumulating), [I, O]
  MatrixXd srr;        // [O, O]
  Sums(int I, int O) : sx(VectorXd::Zero(I)), sr(VectorXd::Zero(O)), sxx(MatrixXd::Zero(I, I)),
                       sxr(MatrixXd::Zero(I, O)), srr(MatrixXd::Zero(O, O)) {}
  void add(const MatrixXd& X, const MatrixXd& R) {  // rows are windows
    n += static_cast<double>(X.rows());
    sx += X.colwise().sum().transpose();
    sr += R.colwise().sum().transpose();
    sxx.selfadjointView<Eigen::Lower>().rankUpdate(X.transpose());
    sxr.noalias() += X.transpose() * R;
    srr.noalias() += R.transpose() * R;
  }
  void operator+=(const Sums& o) {
    n += o.n, sx += o.sx, sr += o.sr, sxx += o.sxx, sxr += o.sxr, srr += o.srr;
  }
};

// The ridge solution on the windows summed in s: weight [O, I] and bias [O] in the raw features.
void solve(const Sums& s, double lambda, MatrixXd* W, VectorXd* b) {
  const VectorXd mx = s.sx / s.n, mr = s.sr / s.n;
  MatrixXd cxx = s.sxx.selfadjointView<Eigen::Lower>();
  cxx = cxx / s.n - mx * mx.transpose();
  const MatrixXd cxr = s.sxr / s.n - mx * mr.transpose();
  // Standardise; a feature that never varies keeps scale 1.
  VectorXd inv_sd(cxx.rows());
  for (Eigen::Index i = 0; i < cxx.rows(); ++i) inv_sd[i] = cxx(i, i) > 1e-12 ? 1 / std::sqrt(cxx(i, i)) : 1.0;
  MatrixXd a = inv_sd.asDiagonal() * cxx * inv_sd.asDiagonal();
  a.diagonal().array() += lambda;
  const MatrixXd v = a.llt().solve(inv_sd.asDiagonal() * cxr);  // [I, O], standardised inputs
  *W = (inv_sd.asDiagonal() * v).transpose();
  *b = mr - *W * mx;
}

// [G·3, O]: the gap's root path from the residual r [(G + 1)·7], as write_gap integrates it
// (gap_path_weight): cm, relative to the straight line to the frame after the gap.
MatrixXd path_map(int G) {
  MatrixXd p = MatrixXd::Zero(G * 3, (G + 1) * 7);
  for (int i = 0; i < G; ++i)
    for (int k = 0; k <= G; ++k)
      for (int c = 0; c < 3; ++c) p(i * 3 + c, k * 7 + c) = gap_path_weight(i, k, G);
  return p;
}

// [O, O]: the residual r [(G + 1)·7] kept to its `modes` slowest shapes over the gap. The root
// path's deviation and each rotation component, as curves over the gap's G frames, are projected
// onto the first `modes` sines sin(pi k (i + 1) / (G + 1)) (the DST-I basis: orthogonal on those
// frames, zero at the frames before and after the gap); the displacements are then the steps of the
// smoothed path. modes >= G keeps everything but the drift write_gap spreads anyway.
MatrixXd smoother(int G, int modes) {
  const int O = (G + 1) * 7, K = std::min(modes, G);
  MatrixXd S(G, K);
  for (int i = 0; i < G; ++i)
    for (int k = 0; k < K; ++k) S(i, k) = std::sqrt(2.0 / (G + 1)) * std::sin(M_PI * (k + 1) * (i + 1) / (G + 1));
  const MatrixXd keep = S * S.transpose();  // [G, G]
  const MatrixXd P = path_map(G);           // [G·3, O]
  MatrixXd Q = MatrixXd::Zero(O, O);
  for (int c = 0; c < 3; ++c) {
    MatrixXd path_c(G, O);  // the path's channel c from r
    for (int i = 0; i < G; ++i) path_c.row(i) = P.row(i * 3 + c);
    const MatrixXd smooth = keep * path_c;
    for (int k = 0; k <= G; ++k) {  // displacement k = path(k) − path(k − 1), path(−1) = path(G) = 0
      if (k < G) Q.row(k * 7 + c) += smooth.row(k);
      if (k > 0) Q.row(k * 7 + c) -= smooth.row(k - 1);
    }
  }
  for (int c = 3; c < 7; ++c)
    for (int i = 0; i < G; ++i)
      for (int j = 0; j < G; ++j) Q(i * 7 + c, j * 7 + c) = keep(i, j);
  return Q;
}

// Sum over the windows in s of |P (r − W x − b)|², from the sums alone (M = P'P).
double path_sse(const Sums& s, const MatrixXd& M, const MatrixXd& W, const VectorXd& b) {
  const MatrixXd sxx = s.sxx.selfadjointView<Eigen::Lower>();
  const VectorXd wsx = W * s.sx;
  const MatrixXd yr = W * s.sxr + b * s.sr.transpose();                                        // sum ŷ r'
  const MatrixXd yy = W * sxx * W.transpose() + wsx * b.transpose() + b * wsx.transpose() + s.n * b * b.transpose();
  return (M.cwiseProduct(s.srr - yr - yr.transpose() + yy)).sum();
}

}  // namespace

std::vector<double> RootRidgeOptions::lambda_grid() { return {1e-4, 1e-3, 3e-3, 1e-2, 3e-2, 0.1, 0.3, 1, 3, 10}; }

RootRidgeFit fit_root_ridge(const std::vector<const motion::Motion*>& captures, const RootRidgeOptions& opt,
                            const std::vector<int>& group) {
  const int G = opt.gap, gs = kGapStart, T = G + 2 * kGapStart, C = opt.context, I = (G + 2 * C) * 7, O = (G + 1) * 7;
  if (opt.stride < 1) throw std::invalid_argument("fit_root_ridge: stride must be >= 1");
  if (C < 1 || C > kGapStart) throw std::invalid_argument("fit_root_ridge: context must be 1 to 64 frames");
  if (opt.modes < 1) throw std::invalid_argument("fit_root_ridge: at least one mode");
  if (!group.empty() && group.size() != captures.size()) throw std::invalid_argument("fit_root_ridge: one group per capture");
  std::vector<Sums> folds(kFolds, Sums(I, O));
  RootRidgeFit fit;
  const int Pj = 4 * (captures.empty() ? 0 : captures[0]->joints() - 1);
  std::vector<float> bj(static_cast<size_t>(T * Pj)), br(static_cast<size_t>(T * 7)), tj(bj.size()), tr(br.size());
  constexpr int kChunk = 256;
  for (size_t c = 0; c < captures.size(); ++c) {
    const motion::Motion& m = *captures[c];
    std::vector<int> starts;
    for (int s = 0; s + T <= m.frames(); s += opt.stride) starts.push_back(s);
    for (size_t at = 0; at < starts.size(); at += kChunk) {
      const int rows = static_cast<int>(std::min<size_t>(kChunk, starts.size() - at));
      MatrixXd X(rows, I), R = MatrixXd::Zero(rows, O);
      for (int r = 0; r < rows; ++r) {
        const int s = starts[at + static_cast<size_t>(r)];
        blended_window(m, s, T, gs, G, bj.data(), br.data());
        motion_window(m, s, T, tj.data(), tr.data());
        for (int i = 0; i < I; ++i) X(r, i) = br[static_cast<size_t>((gs - C) * 7 + i)];
        for (int k = 0; k <= G; ++k) {
          const float* bf = br.data() + (gs + k) * 7;
          const float* tf = tr.data() + (gs + k) * 7;
          for (int ch = 0; ch < 3; ++ch) R(r, k * 7 + ch) = double(tf[ch]) - bf[ch];
          if (k == G) continue;  // the frame after the gap keeps its rotation
          // q and −q are one rotation: the target is the truth's sign nearest the blend's.
          double dot = 0;
          for (int ch = 3; ch < 7; ++ch) dot += double(tf[ch]) * bf[ch];
          const double sign = dot < 0 ? -1 : 1;
          for (int ch = 3; ch < 7; ++ch) R(r, k * 7 + ch) = sign * tf[ch] - bf[ch];
        }
      }
      folds[static_cast<size_t>(group.empty() ? c : static_cast<size_t>(group[c])) % kFolds].add(X, R);
      fit.windows += rows;
    }
  }
  if (fit.windows == 0) throw std::runtime_error("fit_root_ridge: no capture is " + std::to_string(T) + " frames long");
  Sums all(I, O);
  for (const Sums& f : folds) all += f;
  fit.lambda = opt.lambda;
  const MatrixXd Q = smoother(G, opt.modes);  // [O, O], applied to every fit's output
  if (opt.lambda < 0) {
    const MatrixXd P = path_map(G), M = P.transpose() * P;
    const MatrixXd W0 = MatrixXd::Zero(O, I);
    const VectorXd b0 = VectorXd::Zero(O);
    double blend = 0, best = INFINITY;
    for (const Sums& f : folds) blend += path_sse(f, M, W0, b0);
    fit.cv_blend_rms = std::sqrt(blend / (all.n * G));
    for (double lambda : RootRidgeOptions::lambda_grid()) {
      double sse = 0;
      for (int k = 0; k < kFolds; ++k) {
        if (folds[static_cast<size_t>(k)].n == 0) continue;
        Sums rest(I, O);
        for (int j = 0; j < kFolds; ++j)
          if (j != k) rest += folds[static_cast<size_t>(j)];
        MatrixXd W;
        VectorXd b;
        solve(rest, lambda, &W, &b);
        sse += path_sse(folds[static_cast<size_t>(k)], M, Q * W, Q * b);
      }
      const double rms = std::sqrt(sse / (all.n * G));
      fit.cv_rms.emplace_back(lambda, rms);
      if (rms < best) best = rms, fit.lambda = lambda;
    }
  }
  MatrixXd W;
  VectorXd b;
  solve(all, fit.lambda, &W, &b);
  W = Q * W;
  b = Q * b;
  Generator gen(0);
  fit.linear = std::make_shared<nn::Linear>(nn::LinearOptions(I, O), gen);
  for (int o = 0; o < O; ++o) {
    for (int i = 0; i < I; ++i) fit.linear->weight.data()[static_cast<size_t>(o) * I + i] = static_cast<real>(W(o, i));
    fit.linear->bias.data()[o] = static_cast<real>(b[o]);
  }
  return fit;
}

int root_ridge_context(const nn::Linear& ridge) {
  const index_t I = ridge.options.in_features(), O = ridge.options.out_features();
  const index_t G = O / 7 - 1, C2 = I / 7 - G;
  if (O % 7 || I % 7 || G < 2 || C2 % 2 || C2 < 2 || C2 > 2 * kGapStart)
    throw std::runtime_error("root ridge: a Linear(" + std::to_string(I) + ", " + std::to_string(O) +
                             ") is not a map from (G + 2C)·7 root features (C = 1 .. 64) to (G + 1)·7");
  return static_cast<int>(C2 / 2);
}

int root_ridge_gap(const nn::Linear& ridge) {
  root_ridge_context(ridge);  // checks the shape
  return static_cast<int>(ridge.options.out_features() / 7 - 1);
}

void apply_root_ridge(nn::Linear& ridge, index_t N, float* base_r) {
  const int G = root_ridge_gap(ridge), T = G + 2 * kGapStart, C = root_ridge_context(ridge);
  const index_t I = ridge.options.in_features(), O = ridge.options.out_features();
  const real* w = ridge.weight.data();
  const real* bias = ridge.bias.data();
  std::vector<double> out(static_cast<size_t>(O));
  for (index_t n = 0; n < N; ++n) {
    float* window = base_r + n * T * 7;  // [T, 7]; its gap frames are written after all are read
    const float* x = window + (kGapStart - C) * 7;
    for (index_t o = 0; o < O; ++o) {
      double acc = bias[o];
      for (index_t i = 0; i < I; ++i) acc += double(w[o * I + i]) * x[i];
      out[static_cast<size_t>(o)] = acc;
    }
    for (index_t o = 0; o < O; ++o) window[kGapStart * 7 + o] += static_cast<float>(out[static_cast<size_t>(o)]);
  }
}

}  // namespace choreo::method
