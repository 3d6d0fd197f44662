// Stage 2 inpainting: motion windows <-> network tensors, training, evaluation against linear
// blending, and filling a stitched dance's transitions (see stage2.h).
#include "apps/method/stage2.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <stdexcept>

#include "apps/method/progress.h"
#include "core/autograd.h"
#include "core/io.h"
#include "core/ops.h"
#include "core/optim.h"
#include "motion/blend.h"
#include "motion/quat.h"
#include "motion/solver.h"
#include "nn/checkpoint.h"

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

namespace {

// Runs both nets on N windows. joint_in [N, T, Pj], root_in [N, T, 7] with gaps already zeroed.
void run_models(InpaintModels& models, const Tensor& joint_in, const Tensor& root_in, const Tensor& joint_lin,
                const Tensor& root_lin, Tensor* joint_out, Tensor* root_out) {
  NoGradGuard ng;
  models.joint->eval();
  models.root->eval();
  *joint_out = add(models.joint->forward(joint_in), joint_lin);
  *root_out = add(models.root->forward(root_in), root_lin);
}

void zero_gap(Tensor& x) {
  const index_t N = x.size(0), T = x.size(1), P = x.size(2);
  for (index_t n = 0; n < N; ++n)
    for (index_t t = kGapStart; t < kGapStart + kGap && t < T; ++t)
      std::fill_n(x.data() + (n * T + t) * P, P, real(0));
}

void fill_inputs(const Motion& m, int start, Tensor& joint, Tensor& root, index_t n) {
  const index_t Pj = joint.size(2);
  std::vector<float> jw(static_cast<size_t>(kWindow * Pj)), rw(kWindow * 7);
  motion_window(m, start, jw.data(), rw.data());
  std::copy(jw.begin(), jw.end(), joint.data() + n * kWindow * Pj);
  std::copy(rw.begin(), rw.end(), root.data() + n * kWindow * 7);
}

// The window's linear-blend baseline (gap slerped/lerped between its bounding frames): the nets
// predict a residual on top of it, so an untrained or unsure net degrades to the baseline rather
// than to noise. (The input they see is still the paper's: the gap zeroed.)
void fill_linear(const Motion& m, int start, Tensor& joint, Tensor& root, index_t n) {
  const int first = std::max(0, start), last = std::min(m.frames(), start + kWindow);
  Motion w = m.slice(first, last - first);
  const int gs = start + kGapStart - first;
  if (gs >= 1 && gs + kGap < w.frames()) motion::blend_linear(w, gs, kGap);
  fill_inputs(w, start - first, joint, root, n);
}

std::vector<float> row(const Tensor& t, index_t n) {
  const index_t per = t.size(1) * t.size(2);
  return std::vector<float>(t.data() + n * per, t.data() + (n + 1) * per);
}

// Gap errors of `test` against `truth`: mean joint angle (deg) and root position error (mm).
void gap_errors(const Motion& truth, const Motion& test, int gs, int len, double* deg, double* mm) {
  double a = 0, p = 0;
  for (int f = gs; f < gs + len; ++f) {
    for (int j = 1; j < truth.joints(); ++j) a += motion::geodesic(truth.q(f, j), test.q(f, j));
    p += (truth.root_pos[static_cast<size_t>(f)] - test.root_pos[static_cast<size_t>(f)]).norm();
  }
  *deg = a * (180.0 / M_PI) / (len * (truth.joints() - 1));
  *mm = p / len;
}

std::shared_ptr<nn::InpaintNet> make_net(int params, const std::string& plan, Generator& gen) {
  nn::InpaintNetOptions o = nn::InpaintNetOptions::preset(params == 7 ? "root" : "joint", plan);
  o.params = params;
  return std::make_shared<nn::InpaintNet>(o, gen);
}

// The two sub-models as one module ("joint.*", "root.*") so that one optimizer and one checkpoint
// hold the pair. Adam is elementwise, so one Adam over both nets steps exactly as one per net would.
class InpaintPair : public nn::Module {
 public:
  InpaintPair(std::shared_ptr<nn::InpaintNet> joint, std::shared_ptr<nn::InpaintNet> root) : Module("InpaintPair") {
    register_module("joint", std::move(joint));
    register_module("root", std::move(root));
  }
};

}  // namespace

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
  Tensor ji = Tensor::empty({N, kWindow, Pj}), ri = Tensor::empty({N, kWindow, 7});
  Tensor jl = Tensor::empty({N, kWindow, Pj}), rl = Tensor::empty({N, kWindow, 7});
  for (index_t n = 0; n < N; ++n) {
    fill_inputs(m, todo[static_cast<size_t>(n)]->gap_start - kGapStart, ji, ri, n);
    fill_linear(m, todo[static_cast<size_t>(n)]->gap_start - kGapStart, jl, rl, n);
  }
  zero_gap(ji);
  zero_gap(ri);
  Tensor jo, ro;
  run_models(models, ji, ri, jl, rl, &jo, &ro);
  for (index_t n = 0; n < N; ++n) {
    const auto* tw = todo[static_cast<size_t>(n)];
    write_gap(m, tw->gap_start - kGapStart, tw->gap_start, kGap, row(jo, n).data(), row(ro, n).data());
  }
}

void load_captures(const std::string& raw_c3d_dir, const std::string& val_name, std::vector<Motion>* train,
                   std::vector<Motion>* val) {
  if (!fs::is_directory(raw_c3d_dir)) throw std::runtime_error(raw_c3d_dir + ": no such folder");
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(raw_c3d_dir))
    if (e.path().extension() == ".c3d") files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  for (const std::string& f : files) {
    std::cerr << "stage 2: solving " << f << "\n";
    motion::SolvedCapture cap = motion::solve_c3d(f);
    (fs::path(f).stem() == val_name ? val : train)->push_back(std::move(cap.motion));
  }
}

InpaintReport evaluate_inpaint(InpaintModels& models, const std::vector<Motion>& val) {
  InpaintReport r;
  double deg_i = 0, deg_l = 0, mm_i = 0, mm_l = 0;
  int n = 0;
  for (const Motion& m : val) {
    for (int start = 0; start + kWindow <= m.frames(); start += kWindow / 2) {
      const int gs = start + kGapStart;
      if (gs < 1 || gs + kGap >= m.frames()) continue;
      Motion lin = m;
      motion::blend_linear(lin, gs, kGap);
      Tensor ji = Tensor::empty({1, kWindow, joint_params(m)}), ri = Tensor::empty({1, kWindow, 7});
      Tensor jl = Tensor::empty({1, kWindow, joint_params(m)}), rl = Tensor::empty({1, kWindow, 7});
      fill_inputs(m, start, ji, ri, 0);
      fill_linear(m, start, jl, rl, 0);
      zero_gap(ji);
      zero_gap(ri);
      Tensor jo, ro;
      run_models(models, ji, ri, jl, rl, &jo, &ro);
      Motion inp = m;
      write_gap(inp, start, gs, kGap, row(jo, 0).data(), row(ro, 0).data());
      double d, p;
      gap_errors(m, lin, gs, kGap, &d, &p);
      deg_l += d, mm_l += p;
      gap_errors(m, inp, gs, kGap, &d, &p);
      deg_i += d, mm_i += p;
      n++;
    }
  }
  r.val_windows = n;
  if (n) {
    r.val_deg_inpaint = deg_i / n, r.val_deg_linear = deg_l / n;
    r.val_root_mm_inpaint = mm_i / n, r.val_root_mm_linear = mm_l / n;
  }
  return r;
}

InpaintReport train_inpaint(InpaintModels& models, const std::vector<Motion>& train, const std::vector<Motion>& val,
                            const InpaintTrainOptions& opt) {
  std::vector<const Motion*> usable;
  long total_frames = 0;
  for (const Motion& m : train)
    if (m.frames() >= kWindow) usable.push_back(&m), total_frames += m.frames() - kWindow + 1;
  if (usable.empty()) throw std::runtime_error("train-inpaint: no training motion is 192 frames long");
  const int Pj = joint_params(*usable[0]);
  Generator gen(opt.seed);
  if (!models.loaded()) {
    models.joint = make_net(Pj, opt.plan, gen);
    models.root = make_net(7, opt.plan, gen);
  }
  models.joint->train();
  models.root->train();
  InpaintPair pair(models.joint, models.root);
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
  if (ck.resume) {
    nn::CheckpointInfo info = nn::load_checkpoint(ck.path, pair, &adam);
    if (info.extra["data"] != hex64(data_hash))
      throw std::runtime_error(ck.path + ": the training captures differ from the checkpointed run's");
    gen.set_state(info.seed, info.rng_offset);
    rep.steps = static_cast<int>(info.step);
    rep.final_joint_loss = extra_double(info, "joint_loss", ck.path);
    rep.final_root_loss = extra_double(info, "root_loss", ck.path);
    if (rep.steps > opt.steps)
      throw std::runtime_error(ck.path + ": checkpoint is at step " + std::to_string(rep.steps) + " of a " +
                               std::to_string(opt.steps) + "-step run");
  }
  const std::string config = "{\"joint\": " + models.joint->options.to_json() +
                             ", \"root\": " + models.root->options.to_json() + "}";
  Progress progress("train inpaint", opt.steps, rep.steps);
  if (ck.resume) progress.note("resuming " + ck.path + " at step " + std::to_string(rep.steps));
  const index_t B = opt.batch;
  Tensor jt = Tensor::empty({B, kWindow, Pj}), rt = Tensor::empty({B, kWindow, 7});
  Tensor ji = Tensor::empty({B, kWindow, Pj}), ri = Tensor::empty({B, kWindow, 7});
  Tensor jl = Tensor::empty({B, kWindow, Pj}), rl = Tensor::empty({B, kWindow, 7});
  for (int step = rep.steps; step < opt.steps; ++step) {
    for (index_t b = 0; b < B; ++b) {
      // A window start uniform over all valid starts of all motions.
      long k = static_cast<long>(gen.uniform() * static_cast<double>(total_frames));
      size_t mi = 0;
      while (k >= usable[mi]->frames() - kWindow + 1) k -= usable[mi]->frames() - kWindow + 1, mi++;
      fill_inputs(*usable[mi], static_cast<int>(k), jt, rt, b);
      fill_linear(*usable[mi], static_cast<int>(k), jl, rl, b);
    }
    ji.copy_from(jt);
    ri.copy_from(rt);
    zero_gap(ji);
    zero_gap(ri);
    adam.zero_grad();
    Tensor pj = add(models.joint->forward(ji), jl);
    Tensor lj = geodesic_loss(reshape(pj, Shape{B, kWindow, Pj / 4, 4}), reshape(jt, Shape{B, kWindow, Pj / 4, 4}),
                              Reduction::Mean);
    lj.backward();
    Tensor pr = add(models.root->forward(ri), rl);
    Tensor lr = l1_loss(pr, rt);
    lr.backward();
    adam.step();
    rep.final_joint_loss = lj.item();
    rep.final_root_loss = lr.item();
    rep.steps++;
    progress.tick("joint (geodesic) + root", lj.item());  // the loss shown is the joint net's
    if (ck.due(rep.steps) && rep.steps < opt.steps) {
      nn::CheckpointInfo info{pair.type(), config, rep.steps, gen.seed(), gen.offset(), ck.extra, {}};
      info.extra["data"] = hex64(data_hash);
      info.extra["joint_loss"] = exact_text(rep.final_joint_loss);
      info.extra["root_loss"] = exact_text(rep.final_root_loss);
      nn::save_checkpoint(ck.path, pair, &adam, info);
    }
  }
  progress.done();
  InpaintReport ev = evaluate_inpaint(models, val);
  ev.steps = rep.steps;
  ev.train_windows = rep.train_windows;
  ev.final_joint_loss = rep.final_joint_loss;
  ev.final_root_loss = rep.final_root_loss;
  return ev;
}

}  // namespace choreo::method
