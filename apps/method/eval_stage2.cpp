// Stage-2 evaluation: see eval_stage2.h.
#include "apps/method/eval_stage2.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "apps/method/perform.h"
#include "apps/method/progress.h"
#include "audio/times_io.h"
#include "core/autograd.h"
#include "core/io.h"
#include "core/ops.h"
#include "core/optim.h"
#include "motion/blend.h"
#include "motion/bvh.h"
#include "motion/kinematic_beats.h"
#include "motion/metrics.h"
#include "motion/quat.h"
#include "motion/root_align.h"
#include "motion/stitch.h"
#include "nn/checkpoint.h"

namespace fs = std::filesystem;

namespace choreo::method {

using motion::Motion;
using motion::Pooled;

void check_layout(const GapLayout& g) {
  if (g.gap < 2 || g.context < 1 || g.hop < 1)
    throw std::invalid_argument("gap layout: the gap needs >= 2 frames, the context and hop >= 1");
  if (g.window() % 16 != 0)
    throw std::invalid_argument("gap layout: a window of " + std::to_string(g.window()) +
                                " frames is not divisible by 16 (the U-Net pools four times)");
}

std::vector<int> gap_window_starts(int frames, const GapLayout& g) {
  std::vector<int> s;
  for (int start = 0; start + g.window() <= frames; start += g.hop) s.push_back(start);
  return s;
}

std::vector<int> gap_segment_starts(int gap_start, int gap) {
  std::vector<int> s;
  const int n = std::max(1, gap / kSegmentHop);
  for (int k = 0; k < n; ++k) s.push_back(gap_start + kSegmentHop * k - kSegmentFrames / 2);
  return s;
}

// ---------------------------------------------------------------------------------------------
// Feature extractor

void segment_features(const MotionFeatures& feat, const Motion& m, int first, std::vector<float>* out) {
  if (first < 0 || first + kSegmentFrames > m.frames())
    throw std::out_of_range("segment_features: frames " + std::to_string(first) + ".." + std::to_string(first + kSegmentFrames) +
                            " outside a motion of " + std::to_string(m.frames()));
  if (m.skeleton.names != feat.joint_names)
    throw std::invalid_argument("segment_features: the motion's joints differ from the feature extractor's skeleton");
  Motion seg = m.slice(first, kSegmentFrames);
  seg.skeleton.offsets = feat.offsets;
  const Eigen::Vector3d origin(seg.root_pos[0].x(), seg.root_pos[0].y(), 0.0);
  const Eigen::AngleAxisd unturn(-motion::heading(seg.q(0, 0)), Eigen::Vector3d::UnitZ());
  for (int f = 0; f < kSegmentFrames; ++f)
    for (const Eigen::Vector3d& p : motion::forward_kinematics(seg, f)) {
      const Eigen::Vector3d q = unturn * (p - origin) / 1000.0;
      for (int k = 0; k < 3; ++k) out->push_back(static_cast<float>(q[k]));
    }
}

namespace {

// [N, L·C] normalised network input from raw segments.
Tensor normalised(const MotionFeatures& feat, const float* raw, index_t n) {
  const index_t D = static_cast<index_t>(feat.mean.size());
  Tensor x = Tensor::empty({n, D});
  for (index_t i = 0; i < n; ++i)
    for (index_t d = 0; d < D; ++d)
      x.data()[i * D + d] = (raw[i * D + d] - feat.mean[static_cast<size_t>(d)]) / feat.scale[static_cast<size_t>(d)];
  return x;
}

constexpr index_t kEncodeBatch = 512;

}  // namespace

std::vector<float> MotionFeatures::encode(const std::vector<float>& segments) const {
  const index_t D = static_cast<index_t>(mean.size()), K = net->options.code;
  const index_t N = static_cast<index_t>(segments.size()) / D;
  std::vector<float> codes(static_cast<size_t>(N * K));
  NoGradGuard ng;
  net->eval();
  for (index_t at = 0; at < N; at += kEncodeBatch) {
    const index_t n = std::min(kEncodeBatch, N - at);
    Tensor c = net->encode(normalised(*this, segments.data() + at * D, n));
    std::copy(c.data(), c.data() + n * K, codes.begin() + at * K);
  }
  return codes;
}

double MotionFeatures::reconstruction_error(const std::vector<float>& segments) const {
  const index_t D = static_cast<index_t>(mean.size());
  const index_t N = static_cast<index_t>(segments.size()) / D;
  if (N == 0) return 0;
  NoGradGuard ng;
  net->eval();
  double sum = 0;
  for (index_t at = 0; at < N; at += kEncodeBatch) {
    const index_t n = std::min(kEncodeBatch, N - at);
    Tensor x = normalised(*this, segments.data() + at * D, n);
    Tensor y = net->forward(x);
    for (index_t i = 0; i < n * D; ++i) sum += double(y.data()[i] - x.data()[i]) * double(y.data()[i] - x.data()[i]);
  }
  return sum / static_cast<double>(N * D);
}

MotionFeatures train_motion_features(const std::vector<Motion>& train, const std::vector<std::string>& names,
                                     const FeatureTrainOptions& opt) {
  std::vector<const Motion*> usable;
  long total = 0;
  for (const Motion& m : train)
    if (m.frames() >= kSegmentFrames) usable.push_back(&m), total += m.frames() - kSegmentFrames + 1;
  if (usable.empty()) throw std::runtime_error("motion features: no training motion is 16 frames long");
  MotionFeatures feat;
  feat.joint_names = usable[0]->skeleton.names;
  feat.offsets = usable[0]->skeleton.offsets;
  feat.trained_on = names;
  const int C = 3 * static_cast<int>(feat.joint_names.size());
  const size_t D = static_cast<size_t>(kSegmentFrames * C);
  // Normalisation from segments every 8 frames of every training motion (a floor of 1 cm keeps the
  // inputs that are zero by construction — the first frame's root x, y — from blowing up).
  std::vector<float> sample;
  for (const Motion* m : usable)
    for (int s = 0; s + kSegmentFrames <= m->frames(); s += 8) segment_features(feat, *m, s, &sample);
  const size_t N = sample.size() / D;
  std::vector<double> mu(D, 0.0), var(D, 0.0);
  for (size_t i = 0; i < N; ++i)
    for (size_t d = 0; d < D; ++d) mu[d] += sample[i * D + d] / static_cast<double>(N);
  for (size_t i = 0; i < N; ++i)
    for (size_t d = 0; d < D; ++d) var[d] += (sample[i * D + d] - mu[d]) * (sample[i * D + d] - mu[d]) / static_cast<double>(N);
  feat.mean.resize(D), feat.scale.resize(D);
  for (size_t d = 0; d < D; ++d)
    feat.mean[d] = static_cast<float>(mu[d]), feat.scale[d] = static_cast<float>(std::max(std::sqrt(var[d]), 0.01));

  Generator gen(opt.seed);
  nn::MotionAutoencoderOptions ao;
  ao.frames = kSegmentFrames;
  ao.channels = C;
  feat.net = std::make_unique<nn::MotionAutoencoder>(ao, gen);
  feat.net->train();
  AdamOptions adam_o;
  adam_o.lr = opt.lr;
  Adam adam(feat.net->named_parameters(), adam_o);
  Progress progress("train motion features", opt.steps);
  std::vector<float> raw;
  for (int step = 0; step < opt.steps; ++step) {
    raw.clear();
    for (int b = 0; b < opt.batch; ++b) {
      long k = static_cast<long>(gen.uniform() * static_cast<double>(total));
      size_t mi = 0;
      while (k >= usable[mi]->frames() - kSegmentFrames + 1) k -= usable[mi]->frames() - kSegmentFrames + 1, mi++;
      segment_features(feat, *usable[mi], static_cast<int>(k), &raw);
    }
    Tensor x = normalised(feat, raw.data(), opt.batch);
    adam.zero_grad();
    Tensor loss = mse_loss(feat.net->forward(x), x);
    loss.backward();
    adam.step();
    feat.final_loss = loss.item();
    feat.steps++;
    progress.tick("reconstruction (mse)", loss.item());
  }
  progress.done();
  return feat;
}

void save_motion_features(const MotionFeatures& feat, const std::string& path) {
  nn::CheckpointInfo info;
  info.model_type = feat.net->type();
  info.config_json = feat.net->options.to_json();
  info.step = feat.steps;
  nlohmann::json off = nlohmann::json::array();
  for (const auto& o : feat.offsets) off.push_back({o.x(), o.y(), o.z()});
  info.extra = {{"purpose", "stage-2 FID feature extractor (choreo eval-inpaint)"},
                {"input_mean", nlohmann::json(feat.mean).dump()},
                {"input_scale", nlohmann::json(feat.scale).dump()},
                {"skeleton_offsets_mm", off.dump()},
                {"joints", nlohmann::json(feat.joint_names).dump()},
                {"trained_on", nlohmann::json(feat.trained_on).dump()},
                {"final_loss", std::to_string(feat.final_loss)}};
  nn::save_checkpoint(path, *feat.net, nullptr, info);
}

MotionFeatures load_motion_features(const std::string& path) {
  if (!fs::exists(path)) throw std::runtime_error(path + ": no such file");
  const nn::CheckpointInfo head = nn::read_checkpoint_info(path);
  if (head.model_type != "MotionAutoencoder")
    throw std::runtime_error(path + ": a " + head.model_type + " checkpoint, not a motion feature extractor");
  MotionFeatures feat;
  Generator gen(0);
  feat.net = std::make_unique<nn::MotionAutoencoder>(nn::MotionAutoencoderOptions::from_json(head.config_json), gen);
  const nn::CheckpointInfo info = nn::load_checkpoint(path, *feat.net);
  try {
    auto get = [&](const std::string& k) { return nlohmann::json::parse(info.extra.at(k)); };
    feat.mean = get("input_mean").get<std::vector<float>>();
    feat.scale = get("input_scale").get<std::vector<float>>();
    for (const auto& o : get("skeleton_offsets_mm")) feat.offsets.emplace_back(o.at(0), o.at(1), o.at(2));
    feat.joint_names = get("joints").get<std::vector<std::string>>();
    feat.trained_on = get("trained_on").get<std::vector<std::string>>();
    feat.final_loss = std::stod(info.extra.at("final_loss"));
  } catch (const std::exception& e) {
    throw std::runtime_error(path + ": bad feature-extractor metadata (" + e.what() + ")");
  }
  feat.steps = info.step;
  const size_t D = static_cast<size_t>(feat.net->options.inputs());
  if (feat.net->options.frames != kSegmentFrames || feat.mean.size() != D || feat.scale.size() != D ||
      feat.offsets.size() != feat.joint_names.size() || 3 * feat.joint_names.size() != static_cast<size_t>(feat.net->options.channels))
    throw std::runtime_error(path + ": the feature extractor's sizes disagree with its metadata");
  for (float s : feat.scale)
    if (!(s > 0) || !std::isfinite(s)) throw std::runtime_error(path + ": a non-positive input scale");
  return feat;
}

GaussianStats reference_stats(const MotionFeatures& feat, const std::vector<Motion>& motions) {
  std::vector<float> seg;
  for (const Motion& m : motions)
    for (int s = 0; s + kSegmentFrames <= m.frames(); s += kSegmentHop) segment_features(feat, m, s, &seg);
  if (seg.empty()) throw std::runtime_error("motion features: the held-out motions have no 16-frame segment");
  return gaussian_stats(feat.encode(seg), feat.net->options.code);
}

// ---------------------------------------------------------------------------------------------
// The nets at any window

void inpaint_gaps(InpaintModels& nets, const GapLayout& g, const std::vector<GapJob>& jobs) {
  if (jobs.empty()) return;
  const index_t T = g.window(), Pj = nets.joint->options.params, N = static_cast<index_t>(jobs.size());
  if (nets.joint->options.frames != T || (nets.root && nets.root->options.frames != T))
    throw std::invalid_argument("inpaint_gaps: the nets are not built for " + std::to_string(T) + "-frame windows");
  for (const GapJob& j : jobs)
    if (4 * (j.motion->joints() - 1) != Pj)
      throw std::runtime_error("inpainting model expects " + std::to_string(Pj) + " joint parameters, the skeleton has " +
                               std::to_string(4 * (j.motion->joints() - 1)));
  // Every input is read before any gap is written (neighbouring windows may overlap), as in dance.
  std::vector<float> base_j(static_cast<size_t>(N * T * Pj)), base_r(static_cast<size_t>(N * T * 7));
  for (index_t n = 0; n < N; ++n)
    motion_window(*jobs[static_cast<size_t>(n)].motion, jobs[static_cast<size_t>(n)].window_start, static_cast<int>(T),
                  base_j.data() + n * T * Pj, base_r.data() + n * T * 7);
  std::vector<float> out_j(base_j.size()), out_r(base_r.size());
  run_inpaint_nets(nets, N, g.gap_start(), g.gap, base_j.data(), base_r.data(), out_j.data(), out_r.data());
  for (index_t n = 0; n < N; ++n) {
    const GapJob& j = jobs[static_cast<size_t>(n)];
    write_gap(*j.motion, j.window_start, j.window_start + g.gap_start(), g.gap, out_j.data() + n * T * Pj, out_r.data() + n * T * 7);
    for (int f = j.window_start + g.gap_start(); f < j.window_start + g.gap_start() + g.gap; ++f) {
      bool ok = j.motion->root_pos[static_cast<size_t>(f)].allFinite();
      for (int q = 0; q < j.motion->joints() && ok; ++q) ok = j.motion->q(f, q).coeffs().allFinite();
      if (!ok) throw std::runtime_error("the inpainting nets produced a non-finite value (damaged weights?)");
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Scoring

namespace {

// Adds the gap [gs, gs + W) of `x` to `s`: errors against `truth` if given, skating (steps touching
// the gap; on the truth's contacts too if given), jerk (stencils touching the gap) and the FID
// segments.
void score_gap(const Motion& x, const Motion* truth, int gs, int W, const std::vector<double>& floors,
               const motion::ContactOptions& contact, const MotionFeatures& feat, MethodScores* s) {
  if (truth) {
    for (int f = gs; f < gs + W; ++f) {
      for (int j = 1; j < x.joints(); ++j) {
        s->joint_deg.sum += motion::geodesic(truth->q(f, j), x.q(f, j)) * 180.0 / M_PI;
        s->joint_deg.count++;
      }
      s->root_mm.sum += (truth->root_pos[static_cast<size_t>(f)] - x.root_pos[static_cast<size_t>(f)]).norm();
      s->root_mm.count++;
      s->heading_deg.sum += motion::heading_error_deg(truth->q(f, 0), x.q(f, 0));
      s->heading_deg.count++;
    }
    s->skate_on_truth_mm_s.add(motion::foot_skating(x, *truth, gs - 1, gs + W, floors, contact));
  }
  s->skate_mm_s.add(motion::foot_skating(x, gs - 1, gs + W, floors, contact));
  s->jerk_m_s3.add(motion::jerk(x, gs - 3, gs + W + 2));
  for (int first : gap_segment_starts(gs, W)) segment_features(feat, x, first, &s->segments);
}

// The layout's foot planting over the gap [gs, gs + W) of x, if it asks for one.
void plant_gap(const GapLayout& g, Motion& x, int gs, const std::vector<double>& ankle_floors) {
  if (g.plant) motion::plant_feet(x, gs, gs + g.gap - 1, ankle_floors, *g.plant);
}

void finish_fid(MethodScores* s, const MotionFeatures& feat, const GaussianStats& reference) {
  if (s->segments.empty()) return;
  s->fid = frechet_distance(gaussian_stats(feat.encode(s->segments), feat.net->options.code), reference);
}

}  // namespace

GapEvaluation evaluate_gaps(const std::vector<Motion>& held_out, const GapLayout& g, InpaintModels* nets,
                            const MotionFeatures& feat, const GaussianStats& reference,
                            const motion::ContactOptions& contact, int max_windows) {
  check_layout(g);
  GapEvaluation ev;
  ev.layout = g;
  ev.has_nets = nets && nets->loaded();
  InpaintModels at_w;
  if (ev.has_nets) at_w = nets_at_window(*nets, g.window());
  const int gs = g.gap_start(), W = g.gap, T = g.window();
  for (const Motion& m : held_out) {
    const std::vector<double> floors = motion::floor_levels(m, contact);
    std::vector<int> starts = gap_window_starts(m.frames(), g);
    if (max_windows > 0 && static_cast<int>(starts.size()) > max_windows) starts.resize(static_cast<size_t>(max_windows));
    std::vector<Motion> truth, lin, inp;
    for (int start : starts) {
      truth.push_back(m.slice(start, T));
      lin.push_back(truth.back());
      motion::blend_linear(lin.back(), gs, W);
    }
    if (ev.has_nets) {
      inp = lin;
      std::vector<GapJob> jobs;
      for (Motion& w : inp) jobs.push_back({&w, 0});
      inpaint_gaps(at_w, g, jobs);
    }
    if (g.plant) {
      const std::vector<double> ankles = motion::ankle_floor_levels(m);
      for (Motion& x : lin) plant_gap(g, x, gs, ankles);
      for (Motion& x : inp) plant_gap(g, x, gs, ankles);
    }
    for (size_t i = 0; i < truth.size(); ++i) {
      score_gap(truth[i], nullptr, gs, W, floors, contact, feat, &ev.truth);
      score_gap(lin[i], &truth[i], gs, W, floors, contact, feat, &ev.linear);
      if (ev.has_nets) score_gap(inp[i], &truth[i], gs, W, floors, contact, feat, &ev.inpaint);
    }
    ev.windows += static_cast<int>(truth.size());
  }
  finish_fid(&ev.truth, feat, reference);
  finish_fid(&ev.linear, feat, reference);
  if (ev.has_nets) finish_fid(&ev.inpaint, feat, reference);
  return ev;
}

namespace {

// Scores the transitions of one stitched dance into `ev` (the gaps between two different CAUs with
// full context; `at_w` null: linear only) and adds its gap-free segments from `first_frame` on to
// the FID reference.
void add_stitched_dance(const motion::StitchedDance& dance, const std::vector<std::string>& tags, int first_frame,
                        const GapLayout& g, InpaintModels* at_w, const MotionFeatures& feat,
                        const motion::ContactOptions& contact, TransitionEvaluation* ev, std::vector<float>* clip_segments) {
  const int W = g.gap;
  Motion lin = dance.motion;
  std::vector<int> gaps;
  for (const motion::TransitionWindow& tw : dance.transitions) {
    if (tags[static_cast<size_t>(tw.left_clip)] == tags[static_cast<size_t>(tw.right_clip)]) continue;
    if (tw.gap_len != W || tw.gap_start - g.context < 0 || tw.gap_start - g.context + g.window() > lin.frames()) {
      ev->skipped_short++;
      continue;
    }
    gaps.push_back(tw.gap_start);
  }
  if (gaps.empty()) return;
  ev->dances++;
  Motion inp;
  if (at_w) {
    inp = lin;
    std::vector<GapJob> jobs;
    for (int gs : gaps) jobs.push_back({&inp, gs - g.context});
    inpaint_gaps(*at_w, g, jobs);
  }
  const std::vector<double> floors = motion::floor_levels(lin, contact);
  if (g.plant) {
    const std::vector<double> ankles = motion::ankle_floor_levels(lin);
    for (int gs : gaps) {
      if (at_w) plant_gap(g, inp, gs, ankles);
      plant_gap(g, lin, gs, ankles);  // after the nets have read their input from it
    }
  }
  for (int gs : gaps) {
    score_gap(lin, nullptr, gs, W, floors, contact, feat, &ev->linear);
    if (at_w) score_gap(inp, nullptr, gs, W, floors, contact, feat, &ev->inpaint);
  }
  ev->transitions += static_cast<int>(gaps.size());
  // The reference: segments clear of every gap (the skipped ones too) after the first held pose.
  for (int s = first_frame; s + kSegmentFrames <= lin.frames(); s += kSegmentHop) {
    bool clear = true;
    for (const motion::TransitionWindow& tw : dance.transitions)
      clear = clear && (s + kSegmentFrames <= tw.gap_start || s >= tw.gap_start + tw.gap_len);
    if (clear) segment_features(feat, lin, s, clip_segments);
  }
}

void finish_transitions(TransitionEvaluation* ev, const std::vector<float>& clip_segments, const MotionFeatures& feat) {
  if (clip_segments.empty()) return;
  ev->reference_segments = static_cast<long>(clip_segments.size() / feat.mean.size());
  const GaussianStats reference = gaussian_stats(feat.encode(clip_segments), feat.net->options.code);
  finish_fid(&ev->linear, feat, reference);
  if (ev->has_nets) finish_fid(&ev->inpaint, feat, reference);
}

}  // namespace

TransitionEvaluation evaluate_real_transitions(const motion::MotionPack& pack, const std::vector<ExpertDance>& dances,
                                               const GapLayout& g, InpaintModels* nets, const MotionFeatures& feat,
                                               const motion::ContactOptions& contact, int max_dances) {
  check_layout(g);
  TransitionEvaluation ev;
  ev.has_nets = nets && nets->loaded();
  InpaintModels at_w;
  if (ev.has_nets) at_w = nets_at_window(*nets, g.window());
  std::vector<float> clip_segments;
  for (const ExpertDance& d : dances) {
    if (max_dances > 0 && ev.dances >= max_dances) break;
    std::vector<std::string> tags;
    int need = 1;
    for (const std::string& t : d.movements)
      if (pack.has(t)) tags.push_back(t), need += pack.info(t).beats;
    if (tags.size() < 2) continue;
    std::vector<double> beats;
    for (int k = 0; k < need; ++k) beats.push_back(1.0 + k * d.beat_period_s());
    motion::StitchOptions so;
    so.gap = g.gap;
    so.context = g.context;
    const motion::StitchedDance dance = motion::stitch_dance(pack, tags, beats, so);
    add_stitched_dance(dance, tags, static_cast<int>(std::lround(beats.front() * dance.motion.fps)), g,
                       ev.has_nets ? &at_w : nullptr, feat, contact, &ev, &clip_segments);
  }
  finish_transitions(&ev, clip_segments, feat);
  return ev;
}

// ---------------------------------------------------------------------------------------------
// Beat alignment of a dance

namespace {

std::vector<double> kinematic_beat_times(const Motion& m, double from, double to) {
  std::vector<double> t;
  for (double f : motion::kinematic_beats(m)) {
    const double s = f / m.fps;
    if (s >= from && s <= to) t.push_back(s);
  }
  return t;
}

}  // namespace

namespace {

// A `choreo dance` output folder's choreography: its units (timeline.json) and the song's beats
// (beats.txt), checked against each other.
struct DanceFolder {
  std::vector<GeneratedUnit> units;
  std::vector<double> beats;
  std::string transition, feet;
};

DanceFolder read_dance_folder(const std::string& dir) {
  const std::string tl_path = dir + "/timeline.json", beats_path = dir + "/beats.txt";
  for (const std::string& p : {tl_path, beats_path})
    if (!fs::exists(p)) throw std::runtime_error(p + ": no such file (not a `choreo dance` output folder?)");
  nlohmann::json tl;
  try {
    tl = nlohmann::json::parse(read_file(tl_path));
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(tl_path + ": not valid JSON (" + e.what() + ")");
  }
  DanceFolder d;
  d.beats = audio::read_times(beats_path);
  try {
    for (const auto& u : tl.at("units")) {
      GeneratedUnit g;
      g.tag = u.at("tag").get<std::string>();
      g.first_beat = u.at("first_beat").get<int>();
      g.beats = u.at("beats").get<int>();
      d.units.push_back(g);
    }
    d.transition = tl.value("transition", std::string("linear"));
    d.feet = tl.value("feet", std::string("free"));  // timelines from before planting have no key
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(tl_path + ": not a dance timeline (" + e.what() + ")");
  }
  if (d.units.empty()) throw std::runtime_error(tl_path + ": no units");
  if (d.feet != "plant" && d.feet != "free") throw std::runtime_error(tl_path + ": 'feet' is '" + d.feet + "', not plant or free");
  int expect = d.units.front().first_beat;
  for (const GeneratedUnit& u : d.units) {
    if (u.first_beat != expect || u.beats < 1)
      throw std::runtime_error(tl_path + ": unit " + u.tag + " does not start where the previous one ends");
    expect += u.beats;
  }
  if (d.units.front().first_beat < 0 || expect >= static_cast<int>(d.beats.size()))
    throw std::runtime_error(tl_path + ": its units run past the " + std::to_string(d.beats.size()) + " beats of " + beats_path);
  return d;
}

}  // namespace

TransitionEvaluation evaluate_dance_transitions(const std::string& dir, const motion::MotionPack& pack, const GapLayout& g,
                                                InpaintModels* nets, const MotionFeatures& feat,
                                                const motion::ContactOptions& contact) {
  check_layout(g);
  const DanceFolder d = read_dance_folder(dir);
  TransitionEvaluation ev;
  ev.has_nets = nets && nets->loaded();
  InpaintModels at_w;
  if (ev.has_nets) at_w = nets_at_window(*nets, g.window());
  std::vector<std::string> tags;
  for (const GeneratedUnit& u : d.units) tags.push_back(u.tag);
  const int first = d.units.front().first_beat, last = d.units.back().first_beat + d.units.back().beats;
  const std::vector<double> beat_times(d.beats.begin() + first, d.beats.begin() + last + 1);
  motion::StitchOptions so;
  so.gap = g.gap;
  so.context = g.context;
  const motion::StitchedDance dance = motion::stitch_dance(pack, tags, beat_times, so);
  std::vector<float> clip_segments;
  add_stitched_dance(dance, tags, static_cast<int>(std::lround(beat_times.front() * dance.motion.fps)), g,
                     ev.has_nets ? &at_w : nullptr, feat, contact, &ev, &clip_segments);
  finish_transitions(&ev, clip_segments, feat);
  return ev;
}

BeatAlignment dance_beat_alignment(const std::string& dir, const motion::MotionPack& pack, InpaintModels* nets) {
  const DanceFolder d = read_dance_folder(dir);
  const std::vector<double>& beats = d.beats;
  const std::vector<GeneratedUnit>& units = d.units;
  const std::string bvh_path = dir + "/dance.bvh";
  if (!fs::exists(bvh_path)) throw std::runtime_error(bvh_path + ": no such file (not a `choreo dance` output folder?)");
  BeatAlignment r;
  r.transition = d.transition;
  r.feet = d.feet;
  const int b0 = units.front().first_beat, b1 = units.back().first_beat + units.back().beats;
  const double from = beats[static_cast<size_t>(b0)], to = beats[static_cast<size_t>(b1)];
  std::vector<double> music(beats.begin() + b0, beats.begin() + b1 + 1), intervals;
  for (size_t i = 1; i < music.size(); ++i) intervals.push_back(music[i] - music[i - 1]);
  std::nth_element(intervals.begin(), intervals.begin() + static_cast<long>(intervals.size() / 2), intervals.end());
  r.shift_s = 0.5 * intervals[intervals.size() / 2];
  r.music_beats = static_cast<int>(music.size());

  const Motion danced = motion::read_bvh(bvh_path);
  const std::vector<double> kin = kinematic_beat_times(danced, from, to);
  r.kinematic_beats = static_cast<int>(kin.size());
  r.score = motion::beat_alignment_score(kin, beats);
  // Chance: the score's integrand averaged over the span at 1 ms steps.
  constexpr double kSigma = 0.05;
  double sum = 0;
  long n = 0;
  size_t nb = 0;
  for (double t = from; t <= to; t += 0.001, ++n) {
    while (nb + 1 < beats.size() && beats[nb + 1] <= t) ++nb;
    double d = std::abs(t - beats[nb]);
    if (nb + 1 < beats.size()) d = std::min(d, beats[nb + 1] - t);
    sum += std::exp(-d * d / (2 * kSigma * kSigma));
  }
  r.chance_score = n ? sum / static_cast<double>(n) : 0.0;

  std::vector<double> shifted = beats;
  for (double& b : shifted) b += r.shift_s;
  InpaintModels* use = r.transition == "inpaint" && nets && nets->loaded() ? nets : nullptr;
  const motion::FootPlantOptions plant;  // performed as the dance was
  const motion::StitchedDance control = perform_units(units, shifted, pack, use, r.feet == "plant" ? &plant : nullptr);
  const std::vector<double> kin_s = kinematic_beat_times(control.motion, from + r.shift_s, to + r.shift_s);
  r.shifted_kinematic_beats = static_cast<int>(kin_s.size());
  r.shifted_score = motion::beat_alignment_score(kin_s, beats);
  return r;
}

}  // namespace choreo::method
