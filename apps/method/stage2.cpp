// Stage 2 inpainting: motion windows <-> network tensors, training, evaluation against linear
// blending, and filling a stitched dance's transitions (see stage2.h).
#include "apps/method/stage2.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <stdexcept>

#include "apps/method/progress.h"
#include "core/autograd.h"
#include "core/io.h"
#include "core/ops.h"
#include "core/optim.h"
#include "motion/blend.h"
#include "motion/motion_quality.h"
#include "motion/quat.h"
#include "motion/solver.h"
#include "nn/checkpoint.h"
#include "nn/init.h"

namespace fs = std::filesystem;

namespace choreo::method {

using Eigen::AngleAxisd;
using Eigen::Quaterniond;
using Eigen::Vector3d;
using motion::Motion;

namespace {

constexpr double kCmPerUnit = 10.0;  // root displacement features are in cm per frame

int clampf(int f, int frames) { return std::max(0, std::min(frames - 1, f)); }

// Heading of the root at frame f: the yaw (about +Z, the capture's up axis) of the root's x axis.
double heading(const Motion& m, int f) {
  const Vector3d x = m.q(f, 0) * Vector3d::UnitX();
  return std::atan2(x.y(), x.x());
}

void put_quat(float* dst, Quaterniond q, const float* prev) {
  if (prev && (q.w() * prev[0] + q.x() * prev[1] + q.y() * prev[2] + q.z() * prev[3]) < 0) q.coeffs() *= -1;
  if (!prev && q.w() < 0) q.coeffs() *= -1;
  dst[0] = static_cast<float>(q.w());
  dst[1] = static_cast<float>(q.x());
  dst[2] = static_cast<float>(q.y());
  dst[3] = static_cast<float>(q.z());
}

Quaterniond get_quat(const float* src) {
  Quaterniond q(src[0], src[1], src[2], src[3]);
  const double n = q.norm();
  return n > 1e-8 ? Quaterniond(q.coeffs() / n) : Quaterniond::Identity();
}

int joint_params(const Motion& m) { return 4 * (m.joints() - 1); }

}  // namespace

void motion_window(const Motion& m, int start, float* joint, float* root) { motion_window(m, start, kWindow, joint, root); }

void motion_window(const Motion& m, int start, int frames, float* joint, float* root) {
  const int F = m.frames(), J = m.joints(), Pj = joint_params(m);
  const int f0 = clampf(start, F);
  const AngleAxisd unturn(-heading(m, f0), Vector3d::UnitZ());
  const Quaterniond unturn_q(unturn);
  for (int t = 0; t < frames; ++t) {
    const int f = clampf(start + t, F);
    float* jr = joint + static_cast<size_t>(t) * Pj;
    for (int j = 1; j < J; ++j)
      put_quat(jr + 4 * (j - 1), m.q(f, j), t ? jr - Pj + 4 * (j - 1) : nullptr);
    float* rr = root + static_cast<size_t>(t) * 7;
    const int fp = clampf(f - 1, F);
    const Vector3d d = unturn * (m.root_pos[static_cast<size_t>(f)] - m.root_pos[static_cast<size_t>(fp)]) / kCmPerUnit;
    for (int k = 0; k < 3; ++k) rr[k] = static_cast<float>(d[k]);
    put_quat(rr + 3, unturn_q * m.q(f, 0), t ? rr - 7 + 3 : nullptr);
  }
}

void write_gap(Motion& m, int start, int gap_start, int gap_len, const float* joint, const float* root) {
  const int F = m.frames(), J = m.joints(), Pj = joint_params(m);
  if (gap_start < 1 || gap_start + gap_len >= F) throw std::invalid_argument("write_gap: the gap needs a frame on each side");
  const AngleAxisd turn(heading(m, clampf(start, F)), Vector3d::UnitZ());
  const Quaterniond turn_q(turn);
  for (int f = gap_start; f < gap_start + gap_len; ++f) {
    const int t = f - start;
    for (int j = 1; j < J; ++j) m.q(f, j) = get_quat(joint + static_cast<size_t>(t) * Pj + 4 * (j - 1));
    m.q(f, 0) = (turn_q * get_quat(root + static_cast<size_t>(t) * 7 + 3)).normalized();
    const float* d = root + static_cast<size_t>(t) * 7;
    m.root_pos[static_cast<size_t>(f)] = m.root_pos[static_cast<size_t>(f - 1)] + turn * Vector3d(d[0], d[1], d[2]) * kCmPerUnit;
  }
  // Spread the integration drift so the path meets the frame after the gap.
  const int after = gap_start + gap_len;
  const float* d = root + static_cast<size_t>(after - start) * 7;
  const Vector3d predicted = m.root_pos[static_cast<size_t>(after - 1)] + turn * Vector3d(d[0], d[1], d[2]) * kCmPerUnit;
  const Vector3d err = m.root_pos[static_cast<size_t>(after)] - predicted;
  for (int i = 0; i < gap_len; ++i)
    m.root_pos[static_cast<size_t>(gap_start + i)] += err * (double(i + 1) / (gap_len + 1));
}

void blended_window(const Motion& m, int start, int T, int gs, int G, float* joint, float* root) {
  const int first = std::max(0, start), last = std::min(m.frames(), start + T);
  Motion w = m.slice(first, last - first);
  const int g = start + gs - first;
  if (g >= 1 && g + G < w.frames()) motion::blend_linear(w, g, G);
  motion_window(w, start - first, T, joint, root);
}

namespace {

void check_gap_input(const std::string& mode, const std::string& where) {
  if (mode != "zeroed" && mode != "blend")
    throw std::runtime_error(where + ": gap input must be 'zeroed' or 'blend', not '" + mode + "'");
}

// The nets' input from base windows [N, T, P]: a copy, its gap zeroed unless the nets see the blend.
Tensor net_input(const float* base, index_t N, index_t T, index_t P, int gs, int G, bool zero_gap) {
  Tensor x = Tensor::empty({N, T, P});
  std::copy(base, base + N * T * P, x.data());
  if (zero_gap)
    for (index_t n = 0; n < N; ++n) std::fill_n(x.data() + (n * T + gs) * P, G * P, real(0));
  return x;
}

std::shared_ptr<nn::InpaintNet> make_net(int params, const InpaintTrainOptions& opt, int frames, Generator& gen) {
  nn::InpaintNetOptions o = nn::InpaintNetOptions::preset(params == 7 ? "root" : "joint", opt.plan);
  o.params = params;
  o.frames = frames;
  if (!opt.frame_codec) {  // Table 3: the U-Net sees the [T, P] map itself, padded to a multiple of 16
    o.frame_layers = 0;
    o.feat = params;
    o.feat_pad = (params + 15) / 16 * 16;
  }
  auto net = std::make_shared<nn::InpaintNet>(o, gen);
  if (opt.init == "he") {
    // About 25 ReLU layers deep with no normalisation: under PyTorch's default the signal's
    // variance shrinks about sixfold per layer, and the untrained net's output is its last biases.
    for (auto& [name, t] : net->named_parameters()) {
      if (t.dim() >= 2) nn::init::kaiming_uniform_relu(t, gen);
      else std::fill_n(t.data(), t.numel(), real(0));
    }
  }
  if (opt.zero_init) {
    // The last frame-decoder conv starts at zero, so the pair starts exactly at the blend; its
    // gradient is not zero, so it leaves zero at the first step.
    const std::string last =
        o.frame_layers > 0 ? "frame_dec." + std::to_string(2 * (o.frame_layers - 1)) + "." : std::string("unet.head.");
    for (auto& [name, t] : net->named_parameters())
      if (name.rfind(last, 0) == 0) std::fill_n(t.data(), t.numel(), real(0));
  }
  return net;
}

// The two sub-models as one module ("joint.*", "root.*") so that one optimizer and one checkpoint
// hold the pair. Adam is elementwise, so one Adam over both nets steps exactly as one per net would.
class InpaintPair : public nn::Module {
 public:
  InpaintPair(std::shared_ptr<nn::InpaintNet> joint, std::shared_ptr<nn::InpaintNet> root) : Module("InpaintPair") {
    if (joint) register_module("joint", std::move(joint));
    if (root) register_module("root", std::move(root));
  }
};

const nn::InpaintNet& first_net(const InpaintModels& m) { return m.single ? *m.single : *m.joint; }

}  // namespace

void run_inpaint_nets(InpaintModels& nets, index_t N, int gap_start, int gap, const float* base_j, const float* base_r,
                      float* out_j, float* out_r) {
  const index_t T = first_net(nets).options.frames, Pj = inpaint_joint_params(nets);
  check_gap_input(nets.gap_input, "inpainting nets");
  const bool zero = nets.gap_input == "zeroed";
  if (nets.root_ridge && root_ridge_gap(*nets.root_ridge) != gap)
    throw std::runtime_error("the root ridge model was fitted for gaps of " + std::to_string(root_ridge_gap(*nets.root_ridge)) +
                             " frames, not " + std::to_string(gap));
  constexpr index_t kBatch = 8;
  NoGradGuard ng;
  for (auto* n : {nets.joint.get(), nets.root.get(), nets.single.get()})
    if (n) n->eval();
  for (index_t at = 0; at < N; at += kBatch) {
    const index_t b = std::min(kBatch, N - at);
    auto add_base = [&](const Tensor& y, const float* base, float* out, index_t P) {
      for (index_t i = 0; i < b * T * P; ++i) out[at * T * P + i] = y.data()[i] + base[at * T * P + i];
    };
    Tensor ji = net_input(base_j + at * T * Pj, b, T, Pj, gap_start, gap, zero);
    Tensor ri = net_input(base_r + at * T * 7, b, T, 7, gap_start, gap, zero);
    const double sigma = nets.residual_sigma;
    if (nets.single) {
      Tensor y = smooth_in_time(nets.single->forward(concat({ji, ri}, 2)), sigma);
      add_base(slice(y, 2, 0, Pj), base_j, out_j, Pj);
      add_base(slice(y, 2, Pj, Pj + 7), base_r, out_r, 7);
    } else {
      add_base(smooth_in_time(nets.joint->forward(ji), sigma), base_j, out_j, Pj);
      if (nets.root_ridge) {
        std::copy(base_r + at * T * 7, base_r + (at + b) * T * 7, out_r + at * T * 7);
        apply_root_ridge(*nets.root_ridge, b, out_r + at * T * 7);
      } else {
        add_base(smooth_in_time(nets.root->forward(ri), sigma), base_r, out_r, 7);
      }
    }
  }
}

index_t inpaint_joint_params(const InpaintModels& nets) {
  return nets.single ? nets.single->options.params - 7 : nets.joint->options.params;
}

InpaintModels nets_at_window(const InpaintModels& nets, int frames) {
  InpaintModels out;
  out.gap_input = nets.gap_input;
  out.residual_sigma = nets.residual_sigma;
  out.root_ridge = nets.root_ridge;  // fixed to its window; run_inpaint_nets checks the gap
  auto copy = [&](const nn::InpaintNet& src) {
    nn::InpaintNetOptions o = src.options;
    o.frames = frames;
    Generator gen(0);
    auto dst = std::make_unique<nn::InpaintNet>(o, gen);
    const auto sp = src.named_parameters();
    auto dp = dst->named_parameters();
    for (size_t i = 0; i < sp.size(); ++i) dp[i].second.copy_from(sp[i].second);
    return dst;
  };
  if (nets.single) {
    out.single = copy(*nets.single);
  } else {
    out.joint = copy(*nets.joint);
    if (nets.root) out.root = copy(*nets.root);
  }
  return out;
}

void inpaint_transitions(motion::StitchedDance& dance, InpaintModels& models) {
  Motion& m = dance.motion;
  std::vector<const motion::TransitionWindow*> todo;
  for (const auto& tw : dance.transitions)
    if (tw.gap_len == kGap && tw.gap_start - kGapStart >= 0 && tw.gap_start - kGapStart + kWindow <= m.frames() &&
        tw.gap_start + kGap < m.frames())
      todo.push_back(&tw);  // windows cut off by the dance's ends keep their linear blend
  if (todo.empty()) return;
  const index_t N = static_cast<index_t>(todo.size()), Pj = joint_params(m);
  if (models.joint->options.params != Pj)
    throw std::runtime_error("inpainting model expects " + std::to_string(models.joint->options.params) +
                             " joint parameters, the skeleton has " + std::to_string(Pj));
  InpaintModels at = models.joint->options.frames == kWindow ? models : nets_at_window(models, kWindow);
  std::vector<float> bj(static_cast<size_t>(N * kWindow * Pj)), br(static_cast<size_t>(N * kWindow * 7));
  for (index_t n = 0; n < N; ++n)  // every input is read before any gap is written (windows may overlap)
    blended_window(m, todo[static_cast<size_t>(n)]->gap_start - kGapStart, kWindow, kGapStart, kGap,
                   bj.data() + n * kWindow * Pj, br.data() + n * kWindow * 7);
  std::vector<float> oj(bj.size()), orr(br.size());
  run_inpaint_nets(at, N, kGapStart, kGap, bj.data(), br.data(), oj.data(), orr.data());
  for (index_t n = 0; n < N; ++n) {
    const auto* tw = todo[static_cast<size_t>(n)];
    write_gap(m, tw->gap_start - kGapStart, tw->gap_start, kGap, oj.data() + n * kWindow * Pj,
              orr.data() + n * kWindow * 7);
  }
}

void load_captures(const std::string& raw_c3d_dir, const std::string& val_name, std::vector<Motion>* train,
                   std::vector<Motion>* val, const std::vector<std::string>& exclude) {
  if (!fs::is_directory(raw_c3d_dir)) throw std::runtime_error(raw_c3d_dir + ": no such folder");
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(raw_c3d_dir))
    if (e.path().extension() == ".c3d") files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  for (const std::string& f : files) {
    const std::string stem = fs::path(f).stem().string();
    if (stem != val_name && std::find(exclude.begin(), exclude.end(), stem) != exclude.end()) continue;
    std::cerr << "stage 2: solving " << f << "\n";
    motion::SolvedCapture cap = motion::solve_c3d(f);
    (stem == val_name ? val : train)->push_back(std::move(cap.motion));
  }
}

Motion mirror_motion(const Motion& m) {
  const motion::Skeleton& s = m.skeleton;
  const int l = s.find("LeftThigh"), r = s.find("RightThigh");
  if (l < 0 || r < 0) throw std::invalid_argument("mirror_motion: the skeleton has no LeftThigh/RightThigh");
  // S_l reflects the skeleton's own lateral axis (the axis that separates the two hips at rest),
  // S_w the world's y axis (horizontal; Z is up). Rotations map as R' = S_w R S_l for the root and
  // R' = S_l R S_l for every other joint, positions as p' = S_w p: then FK of the result is the
  // reflected dance, on the skeleton reflected by S_l — the same skeleton with its sides swapped.
  int axis = 0;
  (s.offsets[static_cast<size_t>(l)] - s.offsets[static_cast<size_t>(r)]).cwiseAbs().maxCoeff(&axis);
  Eigen::Matrix3d Sl = Eigen::Matrix3d::Identity(), Sw = Eigen::Matrix3d::Identity();
  Sl(axis, axis) = -1;
  Sw(1, 1) = -1;
  std::vector<int> partner(static_cast<size_t>(s.size()));
  for (int j = 0; j < s.size(); ++j) {
    std::string n = s.names[static_cast<size_t>(j)];
    if (n.rfind("Left", 0) == 0) n = "Right" + n.substr(4);
    else if (n.rfind("Right", 0) == 0) n = "Left" + n.substr(5);
    const int p = s.find(n);
    partner[static_cast<size_t>(j)] = p < 0 ? j : p;
  }
  Motion out = m;
  for (int f = 0; f < m.frames(); ++f) {
    out.root_pos[static_cast<size_t>(f)] = Sw * m.root_pos[static_cast<size_t>(f)];
    for (int j = 0; j < s.size(); ++j) {
      const Eigen::Matrix3d R = m.q(f, partner[static_cast<size_t>(j)]).toRotationMatrix();
      out.q(f, j) = Quaterniond((j == 0 ? Sw : Sl) * R * Sl).normalized();
    }
  }
  return out;
}

namespace {

// A window of a motion to score: frames [start, start + T), its gap in the middle.
struct ScoredWindow {
  const Motion* motion;
  int start;
};

// Mean gap errors of the nets and of the blend over windows of T = G + 128 frames: joint angle
// (deg), root position (mm) and foot position (mm; LeftFoot/RightFoot/LeftToe/RightToe, the
// joints that skate), per gap frame.
void score_windows(InpaintModels& nets, const std::vector<ScoredWindow>& windows, int G, InpaintScores* nets_out,
                   InpaintScores* linear_out) {
  const int T = G + 2 * kGapStart, gs = kGapStart;
  InpaintModels at = first_net(nets).options.frames == T ? nets : nets_at_window(nets, T);
  const index_t N = static_cast<index_t>(windows.size());
  if (!N) return;
  const index_t Pj = inpaint_joint_params(at);
  std::vector<float> bj(static_cast<size_t>(N * T * Pj)), br(static_cast<size_t>(N * T * 7));
  for (index_t n = 0; n < N; ++n)
    blended_window(*windows[static_cast<size_t>(n)].motion, windows[static_cast<size_t>(n)].start, T, gs, G,
                   bj.data() + n * T * Pj, br.data() + n * T * 7);
  std::vector<float> oj(bj.size()), orr(br.size());
  run_inpaint_nets(at, N, gs, G, bj.data(), br.data(), oj.data(), orr.data());
  double sums[2][3] = {{0, 0, 0}, {0, 0, 0}};
  motion::Pooled skate[2], jerk[2];
  long frames = 0;
  std::map<const Motion*, std::vector<double>> floors;  // each capture's floor levels, as eval-inpaint sets them
  for (index_t n = 0; n < N; ++n) {
    const ScoredWindow& w = windows[static_cast<size_t>(n)];
    const Motion truth = w.motion->slice(w.start, T);
    Motion lin = truth;
    motion::blend_linear(lin, gs, G);
    Motion inp = lin;
    write_gap(inp, 0, gs, G, oj.data() + n * T * Pj, orr.data() + n * T * 7);
    auto fl = floors.find(w.motion);
    if (fl == floors.end()) fl = floors.emplace(w.motion, motion::floor_levels(*w.motion)).first;
    const Motion* both[2] = {&inp, &lin};
    for (int k = 0; k < 2; ++k) {
      skate[k].add(motion::foot_skating(*both[k], truth, gs - 1, gs + G, fl->second));
      jerk[k].add(motion::jerk(*both[k], gs - 3, gs + G + 2));
    }
    std::vector<int> feet;  // the joints that skate
    for (const std::string& f : motion::ContactOptions{}.joints)
      if (truth.skeleton.find(f) >= 0) feet.push_back(truth.skeleton.find(f));
    for (int f = gs; f < gs + G; ++f) {
      const auto pt = motion::forward_kinematics(truth, f);
      const Motion* ms[2] = {&inp, &lin};
      for (int k = 0; k < 2; ++k) {
        const Motion& t = *ms[k];
        double a = 0;
        for (int j = 1; j < truth.joints(); ++j) a += motion::geodesic(truth.q(f, j), t.q(f, j));
        sums[k][0] += a * (180.0 / M_PI) / (truth.joints() - 1);
        sums[k][1] += (truth.root_pos[static_cast<size_t>(f)] - t.root_pos[static_cast<size_t>(f)]).norm();
        const auto p = motion::forward_kinematics(t, f);
        double e = 0;
        for (int j : feet) e += (p[static_cast<size_t>(j)] - pt[static_cast<size_t>(j)]).norm();
        sums[k][2] += feet.empty() ? 0 : e / static_cast<double>(feet.size());
      }
      frames++;
    }
  }
  InpaintScores* outs[2] = {nets_out, linear_out};
  for (int k = 0; k < 2; ++k) {
    outs[k]->joint_deg = sums[k][0] / frames;
    outs[k]->root_mm = sums[k][1] / frames;
    outs[k]->foot_mm = sums[k][2] / frames;
    outs[k]->skate_mm_s = skate[k].mean();
    outs[k]->jerk_m_s3 = jerk[k].mean();
  }
  nets_out->windows = linear_out->windows = static_cast<int>(N);
}

std::vector<ScoredWindow> protocol_windows(const std::vector<Motion>& motions, int G) {
  std::vector<ScoredWindow> out;
  const int T = G + 2 * kGapStart;
  for (const Motion& m : motions)
    for (int start = 0; start + T <= m.frames(); start += 96)
      if (start + kGapStart >= 1 && start + kGapStart + G < m.frames()) out.push_back({&m, start});
  return out;
}

}  // namespace

InpaintReport evaluate_inpaint(InpaintModels& models, const std::vector<Motion>& val, int gap) {
  InpaintReport r;
  score_windows(models, protocol_windows(val, gap), gap, &r.val_inpaint, &r.val_linear);
  r.val_windows = r.val_inpaint.windows;
  return r;
}

namespace {

// The training losses of one batch (see InpaintTrainOptions for what each term is).
struct BatchLosses {
  Tensor joint, root, path, foot, velocity, foot_velocity, total;
};

// [G + 1, G], transposed: the map from root displacements at window frames gs .. gs + G (cm per
// frame; the last is the frame after the gap) to gap positions (cm, relative to the frame before
// the gap) that write_gap applies: integrate, then spread the miss at the frame after the gap.
Tensor path_matrix(int G) {
  Tensor a = Tensor::zeros({G + 1, G});  // [k, i]
  for (int i = 0; i < G; ++i)
    for (int k = 0; k <= G; ++k)
      a.data()[k * G + i] = static_cast<real>(gap_path_weight(i, k, G));
  return a;
}

// x[:, t + 1] − x[:, t] for the frames first <= t < t + 1 < last of x [B, T, ...]: [B, last − first − 1, ...].
Tensor frame_steps(const Tensor& x, int first, int last) {
  return sub(slice(x, 1, first + 1, last), slice(x, 1, first, last - 1));
}

// Mean Euclidean norm over the last dim of a − b.
Tensor mean_distance(const Tensor& a, const Tensor& b) {
  return mean(sqrt(add_scalar(sum(square(sub(a, b)), a.dim() - 1), real(1e-6))));
}

// The training captures' mean skeleton (the foot loss's FK runs on it).
motion::Skeleton mean_skeleton(const std::vector<const Motion*>& motions) {
  motion::Skeleton s = motions[0]->skeleton;
  for (size_t j = 0; j < s.offsets.size(); ++j) {
    Vector3d sum = Vector3d::Zero();
    for (const Motion* m : motions) sum += m->skeleton.offsets[j];
    s.offsets[j] = sum / static_cast<double>(motions.size());
  }
  return s;
}

}  // namespace

Tensor gap_root_path(const Tensor& root, int gap_start, int gap) {
  const index_t B = root.size(0);
  Tensor d = transpose(slice(slice(root, 1, gap_start, gap_start + gap + 1), 2, 0, 3), 1, 2);  // [B, 3, G + 1]
  Tensor p = matmul(reshape(d, Shape{B * 3, gap + 1}), path_matrix(gap));                   // [B·3, G]
  return transpose(reshape(p, Shape{B, 3, gap}), 1, 2);                                      // [B, G, 3]
}

Tensor smooth_in_time(const Tensor& y, double sigma) {
  if (sigma <= 0) return y;
  const index_t B = y.size(0), T = y.size(1), P = y.size(2);
  Tensor k = Tensor::empty({T, T});  // [s, t]: the weight of frame s in output frame t
  std::vector<double> w(static_cast<size_t>(T));
  for (index_t t = 0; t < T; ++t) {
    double total = 0;
    for (index_t u = 0; u < T; ++u) total += w[static_cast<size_t>(u)] = std::exp(-0.5 * double((t - u) * (t - u)) / (sigma * sigma));
    for (index_t u = 0; u < T; ++u) k.data()[u * T + t] = static_cast<real>(w[static_cast<size_t>(u)] / total);
  }
  Tensor x = reshape(transpose(y, 1, 2), Shape{B * P, T});                 // [B·P, T]
  return transpose(reshape(matmul(x, k), Shape{B, P, T}), 1, 2);           // [B, T, P]
}

Tensor gap_feet(const Tensor& joint, const Tensor& root, const motion::Skeleton& s, int gap_start, int gap) {
  const index_t B = joint.size(0), J = s.size(), G = gap;
  Tensor offsets = Tensor::empty({J, 3});
  for (index_t j = 0; j < J; ++j)
    for (int k = 0; k < 3; ++k) offsets.data()[j * 3 + k] = static_cast<real>(s.offsets[static_cast<size_t>(j)][k] / kCmPerUnit);
  Tensor rot = concat({reshape(slice(slice(root, 1, gap_start, gap_start + G), 2, 3, 7), Shape{B, G, 1, 4}),
                       reshape(slice(joint, 1, gap_start, gap_start + G), Shape{B, G, J - 1, 4})}, 2);  // [B, G, J, 4]
  Tensor pos = forward_kinematics(rot, gap_root_path(root, gap_start, gap), offsets, s.parents);  // [B, G, J, 3]
  std::vector<Tensor> feet;
  for (const std::string& f : motion::ContactOptions{}.joints) {  // the joints that skate
    const int j = s.find(f);
    if (j < 0) throw std::invalid_argument("gap_feet: the skeleton has no " + f);
    feet.push_back(slice(pos, 2, j, j + 1));
  }
  return concat(feet, 2);  // [B, G, 4, 3]
}

namespace {

BatchLosses batch_losses(const Tensor& pj, const Tensor& jt, const Tensor& pr, const Tensor& rt,
                         const motion::Skeleton& skel, const InpaintTrainOptions& opt) {
  const index_t B = pj.size(0), T = pj.size(1), Pj = pj.size(2);
  const int gs = kGapStart, G = opt.gap;
  const bool gap_only = opt.loss_region == "gap";
  auto region = [&](const Tensor& x) { return gap_only ? slice(x, 1, gs, gs + G) : x; };
  const index_t Tr = gap_only ? G : T;
  BatchLosses l;
  l.joint = geodesic_loss(reshape(region(pj), Shape{B, Tr, Pj / 4, 4}), reshape(region(jt), Shape{B, Tr, Pj / 4, 4}),
                          Reduction::Mean);
  l.root = l1_loss(region(pr), region(rt));
  l.total = add(l.joint, l.root);
  if (opt.path_weight > 0) {
    l.path = mean_distance(gap_root_path(pr, gs, G), gap_root_path(rt, gs, G));
    l.total = add(l.total, mul_scalar(l.path, static_cast<real>(opt.path_weight)));
  }
  if (opt.foot_weight > 0 || opt.foot_velocity_weight > 0) {
    const Tensor fp = gap_feet(pj, pr, skel, gs, G), ft = gap_feet(jt, rt, skel, gs, G);  // [B, G, 4, 3]
    if (opt.foot_weight > 0) {
      l.foot = mean_distance(fp, ft);
      l.total = add(l.total, mul_scalar(l.foot, static_cast<real>(opt.foot_weight)));
    }
    if (opt.foot_velocity_weight > 0) {
      l.foot_velocity = mean_distance(frame_steps(fp, 0, G), frame_steps(ft, 0, G));
      l.total = add(l.total, mul_scalar(l.foot_velocity, static_cast<real>(opt.foot_velocity_weight)));
    }
  }
  if (opt.velocity_weight > 0) {
    // The steps gs - 1 -> gs through gs + G - 1 -> gs + G: into, across and out of the gap.
    l.velocity = add(l1_loss(frame_steps(pj, gs - 1, gs + G + 1), frame_steps(jt, gs - 1, gs + G + 1)),
                     l1_loss(frame_steps(pr, gs - 1, gs + G + 1), frame_steps(rt, gs - 1, gs + G + 1)));
    l.total = add(l.total, mul_scalar(l.velocity, static_cast<real>(opt.velocity_weight)));
  }
  return l;
}

void log_line(std::ostream& log, int step, double lr, double train_loss, const InpaintScores& tn, const InpaintScores& tl,
              const InpaintScores& vn, const InpaintScores& vl) {
  auto ratio = [](double a, double b) { return b > 0 ? a / b : 0.0; };
  log << "{\"step\": " << step << ", \"lr\": " << lr << ", \"train_loss\": " << train_loss
      << ", \"train_joint_ratio\": " << ratio(tn.joint_deg, tl.joint_deg)
      << ", \"train_root_ratio\": " << ratio(tn.root_mm, tl.root_mm)
      << ", \"train_foot_ratio\": " << ratio(tn.foot_mm, tl.foot_mm)
      << ", \"train_skate_ratio\": " << ratio(tn.skate_mm_s, tl.skate_mm_s)
      << ", \"train_jerk_ratio\": " << ratio(tn.jerk_m_s3, tl.jerk_m_s3);
  if (vl.windows)
    log << ", \"val_joint_ratio\": " << ratio(vn.joint_deg, vl.joint_deg)
        << ", \"val_root_ratio\": " << ratio(vn.root_mm, vl.root_mm)
        << ", \"val_foot_ratio\": " << ratio(vn.foot_mm, vl.foot_mm)
        << ", \"val_skate_ratio\": " << ratio(vn.skate_mm_s, vl.skate_mm_s)
        << ", \"val_jerk_ratio\": " << ratio(vn.jerk_m_s3, vl.jerk_m_s3) << ", \"val_joint_deg\": " << vn.joint_deg
        << ", \"val_root_mm\": " << vn.root_mm << ", \"val_foot_mm\": " << vn.foot_mm;
  log << "}\n" << std::flush;
}

}  // namespace

void InpaintTrainOptions::validate() const {
  auto need = [](bool ok, const std::string& what) {
    if (!ok) throw std::invalid_argument("train-inpaint: " + what);
  };
  need(gap >= 2 && (gap + 2 * kGapStart) % 16 == 0, "the gap must be at least 2 frames and gap + 128 a multiple of 16");
  need(gap_input == "zeroed" || gap_input == "blend", "gap input must be zeroed or blend");
  need(loss_region == "window" || loss_region == "gap", "loss region must be window or gap");
  need(schedule == "constant" || schedule == "plateau", "schedule must be constant or plateau");
  need(init == "default" || init == "he", "init must be default or he");
  need(std::isfinite(residual_sigma) && residual_sigma >= 0 && residual_sigma <= 32,
       "the residual's smoothing must be 0 to 32 frames");
  for (double w : {path_weight, foot_weight, velocity_weight, foot_velocity_weight})
    need(w >= 0 && std::isfinite(w), "loss weights must be finite and >= 0");
  need(schedule != "plateau" || eval_every > 0, "the plateau schedule needs an evaluation interval");
  need(root_model == "unet" || root_model == "ridge", "root model must be unet or ridge");
  need(root_model == "unet" || sub_models, "a ridge root needs the two sub-models");
  need(std::isfinite(ridge_lambda) && ridge_lambda <= 1e6, "the ridge penalty must be finite (negative: chosen by validation)");
  need(ridge_context >= 1 && ridge_context <= kGapStart, "the ridge context must be 1 to 64 frames");
  need(ridge_modes >= 1, "the ridge modes must be at least 1");
}

InpaintReport train_inpaint(InpaintModels& models, const std::vector<Motion>& train_in, const std::vector<Motion>& val,
                            const InpaintTrainOptions& opt) {
  opt.validate();
  const int G = opt.gap, T = G + 2 * kGapStart;
  std::vector<Motion> mirrored;
  if (opt.mirror)
    for (const Motion& m : train_in) mirrored.push_back(mirror_motion(m));
  std::vector<const Motion*> usable;
  std::vector<int> capture_of;  // the training capture each usable motion is (or mirrors)
  long total_frames = 0;
  for (const std::vector<Motion>* set : {&train_in, static_cast<const std::vector<Motion>*>(&mirrored)})
    for (size_t i = 0; i < set->size(); ++i)
      if ((*set)[i].frames() >= T)
        usable.push_back(&(*set)[i]), capture_of.push_back(static_cast<int>(i)), total_frames += (*set)[i].frames() - T + 1;
  if (usable.empty()) throw std::runtime_error("train-inpaint: no training motion is " + std::to_string(T) + " frames long");
  const int Pj = joint_params(*usable[0]);
  Generator gen(opt.seed);
  if (!models.loaded()) {
    if (opt.sub_models) {
      models.joint = make_net(Pj, opt, T, gen);
      if (opt.root_model == "unet") models.root = make_net(7, opt, T, gen);
    } else {
      models.single = make_net(Pj + 7, opt, T, gen);
    }
    models.gap_input = opt.gap_input;
    models.residual_sigma = opt.residual_sigma;
    if (opt.root_model == "ridge") {
      // Fitted before the joint net trains (and again, to the same bytes, when a run resumes).
      RootRidgeOptions ro;
      ro.gap = G;
      ro.lambda = opt.ridge_lambda;
      ro.context = opt.ridge_context;
      ro.modes = opt.ridge_modes;
      RootRidgeFit fit = fit_root_ridge(usable, ro, capture_of);
      for (const auto& [lambda, rms] : fit.cv_rms)
        std::cerr << "root ridge: lambda " << lambda << ": validation root path " << rms << " cm (blend "
                  << fit.cv_blend_rms << ")\n";
      std::cerr << "root ridge: lambda " << fit.lambda << " on " << fit.windows << " windows\n";
      models.root_ridge = fit.linear;
    }
  }
  auto train_mode = [&] {
    for (auto* n : {models.joint.get(), models.root.get(), models.single.get()})
      if (n) n->train();
  };
  train_mode();
  InpaintPair pair(models.single ? models.single : models.joint, models.root);
  AdamOptions ao;
  ao.lr = opt.lr;
  Adam adam(pair.named_parameters(), ao);
  InpaintReport rep;
  rep.train_windows = static_cast<int>(total_frames);
  const CheckpointPlan& ck = opt.checkpoint;
  // What the run trains on, so that a resume on other captures is refused rather than silently different.
  std::uint64_t data_hash = kFnv1a64Start;
  for (const Motion* m : usable) {
    data_hash = fnv1a64(m->root_pos.data(), m->root_pos.size() * sizeof(Eigen::Vector3d), data_hash);
    data_hash = fnv1a64(m->rot.data(), m->rot.size() * sizeof(Eigen::Quaterniond), data_hash);
  }
  // Fixed training windows for the curves, drawn once from their own stream (the sampler's is untouched).
  std::vector<ScoredWindow> train_probe;
  {
    Generator probe(opt.seed ^ 0x9e3779b97f4a7c15ULL);
    for (int i = 0; i < 48; ++i) {
      const Motion* m = usable[std::min(usable.size() - 1, static_cast<size_t>(probe.uniform() * usable.size()))];
      const int start = static_cast<int>(probe.uniform() * (m->frames() - T + 1));
      train_probe.push_back({m, std::min(start, m->frames() - T)});
    }
  }
  const std::vector<ScoredWindow> val_windows = protocol_windows(val, G);
  // ReduceLROnPlateau on the training loss averaged over each evaluation interval: halve after
  // `patience` intervals without a 1 % improvement on the best.
  ReduceLROnPlateauOptions po;
  po.factor = 0.5;
  po.patience = opt.patience;
  po.threshold = 0.01;
  ReduceLROnPlateau plateau(adam, po);
  double interval_loss = 0;
  long interval_steps = 0, log_bytes = 0;
  if (ck.resume) {
    nn::CheckpointInfo info = nn::load_checkpoint(ck.path, pair, &adam);
    if (info.extra["data"] != hex64(data_hash))
      throw std::runtime_error(ck.path + ": the training captures differ from the checkpointed run's");
    gen.set_state(info.seed, info.rng_offset);
    rep.steps = static_cast<int>(info.step);
    rep.final_joint_loss = extra_double(info, "joint_loss", ck.path);
    rep.final_root_loss = extra_double(info, "root_loss", ck.path);
    interval_loss = extra_double(info, "interval_loss", ck.path);
    interval_steps = extra_long(info, "interval_steps", ck.path);
    plateau.import_state(info.extra["plateau"], ck.path);
    log_bytes = extra_long(info, "log_bytes", ck.path);
    if (rep.steps > opt.steps)
      throw std::runtime_error(ck.path + ": checkpoint is at step " + std::to_string(rep.steps) + " of a " +
                               std::to_string(opt.steps) + "-step run");
  }
  // The log continues where the checkpoint left it (lines written after it are written again).
  std::ofstream log;
  if (!opt.log_path.empty()) {
    if (ck.resume) {
      std::error_code ec;
      if (fs::file_size(opt.log_path, ec) < static_cast<std::uintmax_t>(log_bytes) || ec)
        throw std::runtime_error(opt.log_path + ": the training log is shorter than its checkpoint says (" +
                                 std::to_string(log_bytes) + " bytes)");
      fs::resize_file(opt.log_path, static_cast<std::uintmax_t>(log_bytes));
      log.open(opt.log_path, std::ios::app);
    } else {
      log.open(opt.log_path);
    }
    if (!log) throw std::runtime_error(opt.log_path + ": cannot write the training log");
  }
  const std::string config = models.single ? "{\"joint\": " + models.single->options.to_json() + "}"
                                           : "{\"joint\": " + models.joint->options.to_json() + ", \"root\": " +
                                                 (models.root ? models.root->options.to_json() : "\"ridge\"") + "}";
  const motion::Skeleton skel = mean_skeleton(usable);
  Progress progress("train inpaint", opt.steps, rep.steps);
  if (ck.resume) progress.note("resuming " + ck.path + " at step " + std::to_string(rep.steps));
  const index_t B = opt.batch;
  Tensor jt = Tensor::empty({B, T, Pj}), rt = Tensor::empty({B, T, 7});
  std::vector<float> jl(static_cast<size_t>(B * T * Pj)), rl(static_cast<size_t>(B * T * 7));
  const bool zero = models.gap_input == "zeroed";
  const std::uint64_t first_offset = gen.offset();
  for (int step = rep.steps; step < opt.steps; ++step) {
    if (opt.overfit_one_batch) gen.set_state(opt.seed, first_offset);  // the same windows every step
    for (index_t b = 0; b < B; ++b) {
      // A window start uniform over all valid starts of all motions.
      long k = static_cast<long>(gen.uniform() * static_cast<double>(total_frames));
      size_t mi = 0;
      while (k >= usable[mi]->frames() - T + 1) k -= usable[mi]->frames() - T + 1, mi++;
      motion_window(*usable[mi], static_cast<int>(k), T, jt.data() + b * T * Pj, rt.data() + b * T * 7);
      blended_window(*usable[mi], static_cast<int>(k), T, kGapStart, G, jl.data() + b * T * Pj, rl.data() + b * T * 7);
    }
    Tensor jb = net_input(jl.data(), B, T, Pj, kGapStart, G, false), rb = net_input(rl.data(), B, T, 7, kGapStart, G, false);
    adam.zero_grad();
    Tensor ji = net_input(jl.data(), B, T, Pj, kGapStart, G, zero), ri = net_input(rl.data(), B, T, 7, kGapStart, G, zero);
    Tensor pj, pr;
    const double sigma = models.residual_sigma;
    if (models.single) {
      Tensor y = smooth_in_time(models.single->forward(concat({ji, ri}, 2)), sigma);
      pj = add(slice(y, 2, 0, Pj), jb);
      pr = add(slice(y, 2, Pj, Pj + 7), rb);
    } else {
      pj = add(smooth_in_time(models.joint->forward(ji), sigma), jb);
      if (models.root_ridge) {  // a fixed root: the losses through it train the joint net only
        pr = Tensor::empty({B, T, 7});
        std::copy(rl.begin(), rl.end(), pr.data());
        apply_root_ridge(*models.root_ridge, B, pr.data());
      } else {
        pr = add(smooth_in_time(models.root->forward(ri), sigma), rb);
      }
    }
    BatchLosses l = batch_losses(pj, jt, pr, rt, skel, opt);
    l.total.backward();
    adam.step();
    rep.final_joint_loss = l.joint.item();
    rep.final_root_loss = l.root.item();
    interval_loss += l.total.item();
    interval_steps++;
    rep.steps++;
    progress.tick("loss", l.total.item());
    if (opt.eval_every > 0 && rep.steps % opt.eval_every == 0) {
      const double mean_loss = interval_loss / static_cast<double>(interval_steps);
      interval_loss = 0, interval_steps = 0;
      if (log.is_open()) {
        InpaintScores tn, tl, vn, vl;
        score_windows(models, train_probe, G, &tn, &tl);
        if (!val_windows.empty()) score_windows(models, val_windows, G, &vn, &vl);
        train_mode();
        log_line(log, rep.steps, adam.lr(), mean_loss, tn, tl, vn, vl);
        log_bytes = static_cast<long>(log.tellp());
      }
      if (opt.schedule == "plateau" && plateau.step(mean_loss))
        progress.note("learning rate now " + std::to_string(adam.lr()));
    }
    if (ck.due(rep.steps) && rep.steps < opt.steps) {
      nn::CheckpointInfo info{pair.type(), config, rep.steps, gen.seed(), gen.offset(), ck.extra, {}};
      info.extra["data"] = hex64(data_hash);
      info.extra["joint_loss"] = exact_text(rep.final_joint_loss);
      info.extra["root_loss"] = exact_text(rep.final_root_loss);
      info.extra["interval_loss"] = exact_text(interval_loss);
      info.extra["interval_steps"] = std::to_string(interval_steps);
      info.extra["plateau"] = plateau.export_state();
      info.extra["log_bytes"] = std::to_string(log_bytes);
      nn::save_checkpoint(ck.path, pair, &adam, info);
    }
  }
  progress.done();
  InpaintReport ev = evaluate_inpaint(models, val, G);
  ev.steps = rep.steps;
  ev.train_windows = rep.train_windows;
  ev.final_joint_loss = rep.final_joint_loss;
  ev.final_root_loss = rep.final_root_loss;
  return ev;
}

}  // namespace choreo::method
