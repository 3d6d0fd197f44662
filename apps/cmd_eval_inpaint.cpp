// `choreo eval-inpaint CAPTURE...`: stage 2 measured — linear blending beside the inpainting nets on
// ground-truth gaps of held-out captures (joint, root and heading errors, foot skating, jerk, FID),
// on the real transitions of stitched expert dances (skating, jerk, FID), and the beat alignment
// of a `choreo dance` output beside a shifted-grid control (apps/method/eval_stage2.h).
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <set>

#include <nlohmann/json.hpp>

#include "apps/assets.h"
#include "apps/cli.h"
#include "apps/method/choreography.h"
#include "apps/method/eval_stage2.h"
#include "apps/method/stage2_weights.h"
#include "core/io.h"
#include "core/safetensors.h"
#include "motion/blend.h"
#include "motion/bvh.h"
#include "motion/solver.h"

namespace fs = std::filesystem;
using namespace choreo;
using namespace choreo::method;

namespace {

motion::Motion read_capture(const std::string& path) {
  if (!fs::exists(path)) throw std::runtime_error(path + ": no such file");
  const std::string ext = fs::path(path).extension().string();
  if (ext == ".c3d" || ext == ".C3D") return motion::solve_c3d(path).motion;
  if (ext == ".bvh" || ext == ".BVH") return motion::read_bvh(path);
  throw std::runtime_error(path + ": not a .c3d or .bvh capture");
}

// The training captures of the feature extractor: every DATA/raw_c3d capture not held out.
void load_training_captures(const std::string& dir, const std::set<std::string>& held_out, std::vector<motion::Motion>* motions,
                            std::vector<std::string>* names) {
  if (!fs::is_directory(dir)) throw std::runtime_error(dir + ": no such folder (the raw captures the feature extractor trains on)");
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".c3d" && !held_out.count(e.path().stem().string())) files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  for (const std::string& f : files) {
    std::cerr << "eval-inpaint: solving " << f << "\n";
    motions->push_back(motion::solve_c3d(f).motion);
    names->push_back(fs::path(f).stem().string());
  }
  if (motions->empty()) throw std::runtime_error(dir + ": no training capture left after holding out the evaluated ones");
}

double cm_s(const motion::Pooled& p) { return p.mean() / 10.0; }

nlohmann::json scores_json(const std::string& method, const MethodScores& s, bool with_truth, size_t segment_size) {
  nlohmann::json j;
  if (with_truth) {
    j[method + "_joint_deg"] = s.joint_deg.mean();
    j[method + "_root_mm"] = s.root_mm.mean();
    j[method + "_heading_deg"] = s.heading_deg.mean();
    j[method + "_foot_skate_cm_s"] = cm_s(s.skate_on_truth_mm_s);  // where the truth's feet were planted
    j[method + "_foot_skate_own_contact_cm_s"] = cm_s(s.skate_mm_s);
  } else {
    j[method + "_foot_skate_cm_s"] = cm_s(s.skate_mm_s);
  }
  j[method + "_foot_contact_steps"] = s.skate_mm_s.count;
  j[method + "_jerk_m_s3"] = s.jerk_m_s3.mean();
  j[method + "_fid"] = s.fid;
  j[method + "_fid_segments"] = s.segments.size() / segment_size;
  return j;
}

std::string num(double v, int decimals) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", decimals, v);
  return b;
}

void print_row(const std::string& what, const std::vector<std::string>& cells) {
  std::string line = what + std::string(what.size() < 24 ? 24 - what.size() : 1, ' ');
  for (const auto& c : cells) line += std::string(c.size() < 12 ? 12 - c.size() : 1, ' ') + c;
  std::cout << line << "\n";
}

// One ground-truth gap as curves for a figure: per frame of the window, the rotation angle (deg) of
// a few joints relative to their parents, and the root's ground path (mm), for the truth, the blend
// and (with nets) the inpainting.
nlohmann::json transition_curves(const motion::Motion& m, const GapLayout& g, const InpaintModels& nets, int k) {
  const std::vector<int> starts = gap_window_starts(m.frames(), g);
  if (k >= static_cast<int>(starts.size()))
    throw std::runtime_error("--curves-window " + std::to_string(k) + ": the capture has " + std::to_string(starts.size()) +
                             " windows at this gap");
  std::vector<std::pair<std::string, motion::Motion>> methods;
  methods.emplace_back("truth", m.slice(starts[static_cast<size_t>(k)], g.window()));
  methods.emplace_back("linear", methods[0].second);
  motion::blend_linear(methods[1].second, g.gap_start(), g.gap);
  if (nets.loaded()) {
    methods.emplace_back("inpaint", methods[1].second);
    InpaintModels at = nets_at_window(nets, g.window());
    inpaint_gaps(at, g, {{&methods.back().second, 0}});
  }
  nlohmann::json out{{"window_start", starts[static_cast<size_t>(k)]}, {"gap_start", g.gap_start()}, {"gap", g.gap},
                     {"fps", m.fps}};
  const std::vector<std::string> joints = {"LeftThigh", "RightThigh", "LeftShank", "RightShank", "Spine"};
  for (const auto& [name, mo] : methods) {
    nlohmann::json j;
    for (const std::string& jn : joints) {
      const int id = mo.skeleton.find(jn);
      if (id < 0) continue;
      std::vector<double> deg;
      for (int f = 0; f < mo.frames(); ++f) {
        const Eigen::Quaterniond& q = mo.q(f, id);
        deg.push_back(2 * std::atan2(q.vec().norm(), std::abs(q.w())) * 180 / M_PI);
      }
      j["joint_deg"][jn] = deg;
    }
    std::vector<double> x, y;
    for (const auto& p : mo.root_pos) x.push_back(p.x()), y.push_back(p.y());
    j["root_x_mm"] = x;
    j["root_y_mm"] = y;
    out["methods"][name] = j;
  }
  return out;
}

int run_eval_inpaint(const std::vector<std::string>& argv) {
  cli::Args args("eval-inpaint",
                 "Score stage-2 transitions: linear blending beside the inpainting nets. On ground-truth\n"
                 "gaps of the held-out CAPTUREs (.c3d or .bvh; windows every 96 frames, the middle W frames\n"
                 "filled from 64 frames of context each side): joint, root and heading errors, foot skating,\n"
                 "jerk and FID. On the real transitions of the expert dances stitched from the pack: skating,\n"
                 "jerk and FID. With --dance, the beat alignment of a `choreo dance` output beside a control.");
  args.positional("CAPTURE", "held-out captures, never used in training", true)
      .option("--inpaint", "PREFIX", "stage-2 weights PREFIX_joint/_root.safetensors (default: the shipped ones, if any)",
              "<assets>/models/inpaint")
      .option("--window", "W", "gap length in frames: 16, 32, 64 or 128 (the nets were trained at 64)", "64")
      .option("--json", "FILE", "also write the figures as JSON")
      .option("--features", "FILE", "the FID feature extractor (a motion autoencoder); trained and written if absent",
              "motion_features.safetensors")
      .flag("--train-features", "train the feature extractor on DATA/raw_c3d minus the CAPTUREs, even if FILE exists")
      .option("--feature-steps", "N", "training steps of the feature extractor (batch 128, Adam 1e-3)", "2000")
      .option("--data", "DIR", "the ChoreoNet data folder (raw_c3d/, choreography/)", "../shared/data/choreonet")
      .option("--pack", "DIR", "motion pack for the real transitions and the --dance control", "<assets>/pack")
      .option("--dance", "DIR", "a `choreo dance` output folder: beat alignment against a shifted-grid control")
      .option("--max-windows", "N", "at most N ground-truth windows per capture (0: all)", "0")
      .option("--max-dances", "N", "real transitions of at most N expert dances (0: all; -1: none)", "0")
      .option("--contact-height", "MM", "a foot is in contact within this height of its floor level...", "40")
      .option("--contact-speed", "MM_S", "...and slower than this horizontally (docs/method.md §6)", "500")
      .flag("--plant-feet", "plant the feet in every method's gaps by two-bone IK before scoring (motion/foot_plant.h)")
      .option("--plant-speed", "MM_S", "with --plant-feet: a low ankle slower than this is planted", "1500")
      .option("--seed", "S", "seed of the feature extractor's training", "0")
      .option("--curves", "FILE", "write one ground-truth gap's joint-angle and root curves (truth, blend, nets) as JSON")
      .option("--curves-window", "K", "which window of the first CAPTURE --curves shows (0-based)", "10")
      .threads("2", "OpenMP threads (results are identical at any count)");
  if (!args.parse(argv)) return 0;
  GapLayout layout;
  layout.gap = args.get_int("--window", 2, 1024);
  if (layout.gap != 16 && layout.gap != 32 && layout.gap != 64 && layout.gap != 128)
    throw cli::UsageError("--window must be 16, 32, 64 or 128");
  const int max_windows = args.get_int("--max-windows", 0, 1000000);
  const int max_dances = args.get_int("--max-dances", -1, 1000000);
  FeatureTrainOptions fopt;
  fopt.steps = args.get_int("--feature-steps", 1, 10000000);
  fopt.seed = static_cast<std::uint64_t>(args.get_int("--seed", 0, 2147483647));
  const std::string data = args.get("--data");
  motion::ContactOptions contact;
  contact.height_mm = args.get_double("--contact-height", 1, 1000);
  contact.speed_mm_s = args.get_double("--contact-speed", 1, 100000);
  if (args.has("--plant-feet")) {
    motion::FootPlantOptions plant;
    plant.height_mm = contact.height_mm;
    plant.plant_speed_mm_s = args.get_double("--plant-speed", 1, 100000);
    layout.plant = plant;
  }

  // Held-out captures.
  std::vector<motion::Motion> held_out;
  std::set<std::string> held_names;
  for (const std::string& p : args.positionals()) {
    held_out.push_back(read_capture(p));
    held_names.insert(fs::path(p).stem().string());
    if (held_out.back().frames() < layout.window())
      std::cerr << "eval-inpaint: warning: " << p << " has " << held_out.back().frames() << " frames, fewer than one "
                << layout.window() << "-frame window\n";
  }

  // The nets, if any; they must not have trained on a held-out capture.
  InpaintModels nets;
  std::string nets_note;
  bool trained_at_gap = false;
  const std::string prefix = app::resolve_asset(args.get("--inpaint"));
  if (args.has("--inpaint") || fs::exists(prefix + "_joint.safetensors")) {
    nets = load_inpaint_models(prefix);
    // train-inpaint trains on every DATA/raw_c3d capture but the one it records as held out.
    const auto meta = load_safetensors(prefix + "_joint.safetensors").metadata;
    const auto it = meta.find("val_capture");
    const auto ex = meta.find("excluded_captures");  // comma-separated; never read in training
    auto excluded = [&](const std::string& h) {
      if (ex == meta.end()) return false;
      const std::string list = "," + ex->second + ",";
      return list.find("," + h + ",") != std::string::npos;
    };
    std::set<std::string> trained_captures;
    if (fs::is_directory(data + "/raw_c3d"))
      for (const auto& e : fs::directory_iterator(data + "/raw_c3d"))
        if (e.path().extension() == ".c3d") trained_captures.insert(e.path().stem().string());
    if (it == meta.end())
      std::cerr << "eval-inpaint: warning: " << prefix << "_joint.safetensors does not say which capture it held out\n";
    else
      for (const std::string& h : held_names)
        if (it->second != h && !excluded(h) && trained_captures.count(h))
          throw std::runtime_error(prefix + "_joint.safetensors: trained with capture " + it->second +
                                   " held out, so it has trained on " + h + ": not a held-out score");
    const int trained_gap = nets.joint->options.frames - layout.window() + layout.gap;
    trained_at_gap = trained_gap == layout.gap;
    nets_note = trained_at_gap ? "trained at this gap"
                               : "trained at a " + std::to_string(trained_gap) + "-frame gap, run here on " +
                                     std::to_string(layout.window()) + "-frame windows (the nets are convolutional in time)";
  } else {
    nets_note = "no inpainting weights: none are shipped and --inpaint was not given";
  }

  // The feature extractor.
  const std::string feat_path = args.get("--features");
  MotionFeatures feat;
  if (args.has("--train-features") || !fs::exists(feat_path)) {
    std::vector<motion::Motion> train;
    std::vector<std::string> names;
    load_training_captures(data + "/raw_c3d", held_names, &train, &names);
    feat = train_motion_features(train, names, fopt);
    save_motion_features(feat, feat_path);
    std::cerr << "eval-inpaint: wrote the feature extractor " << feat_path << " (" << feat.steps << " steps on "
              << names.size() << " captures, reconstruction mse " << feat.final_loss << ")\n";
  } else {
    feat = load_motion_features(feat_path);
  }
  for (const std::string& h : held_names)
    if (std::find(feat.trained_on.begin(), feat.trained_on.end(), h) != feat.trained_on.end())
      throw std::runtime_error(feat_path + ": trained on capture " + h + ", which is being evaluated; retrain with --train-features");

  for (size_t i = 0; i < held_out.size(); ++i)
    if (held_out[i].skeleton.names != feat.joint_names)
      throw std::runtime_error(args.positionals()[i] + ": its " + std::to_string(held_out[i].joints()) +
                               " joints are not the solver's skeleton that the feature extractor and the nets use");
  std::vector<float> ref_segments;
  for (const motion::Motion& m : held_out)
    for (int s = 0; s + kSegmentFrames <= m.frames(); s += kSegmentHop) segment_features(feat, m, s, &ref_segments);
  if (ref_segments.empty()) throw std::runtime_error("the held-out captures have no 16-frame segment");
  const GaussianStats reference = gaussian_stats(feat.encode(ref_segments), feat.net->options.code);
  const size_t D = feat.mean.size();

  std::cerr << "eval-inpaint: ground-truth gaps of " << layout.gap << " frames\n";
  const GapEvaluation gaps = evaluate_gaps(held_out, layout, &nets, feat, reference, contact, max_windows);
  if (gaps.windows == 0)
    throw std::runtime_error("no " + std::to_string(layout.window()) + "-frame window fits in the captures: nothing to score");

  nlohmann::json out;
  out["protocol"] = {{"captures", args.positionals()},
                     {"window", layout.gap},
                     {"window_frames", layout.window()},
                     {"context_frames", layout.context},
                     {"hop_frames", layout.hop},
                     {"segment_frames", kSegmentFrames},
                     {"segment_hop_frames", kSegmentHop},
                     {"contact_height_mm", contact.height_mm},
                     {"contact_speed_mm_s", contact.speed_mm_s},
                     {"plant_feet", layout.plant.has_value()},
                     {"plant_speed_mm_s", layout.plant ? layout.plant->plant_speed_mm_s : 0.0},
                     {"reference_segments", reference.count},
                     {"features", feat_path},
                     {"features_trained_on", feat.trained_on},
                     {"features_steps", feat.steps},
                     {"features_train_mse", feat.final_loss},
                     {"features_heldout_mse", feat.reconstruction_error(ref_segments)},
                     {"inpaint_weights", nets.loaded() ? prefix : ""},
                     {"inpaint_note", nets_note}};
  nlohmann::json g = {{"windows", gaps.windows}};
  g.update(scores_json("linear", gaps.linear, true, D));
  if (gaps.has_nets) g.update(scores_json("inpaint", gaps.inpaint, true, D));
  g.update(scores_json("truth", gaps.truth, false, D));
  out["ground_truth_gaps"] = g;

  auto cell = [](bool have, double v, int d) { return have ? num(v, d) : std::string("-"); };
  std::cout << "ground-truth gaps: " << gaps.windows << " windows of " << layout.window() << " frames, gap " << layout.gap
            << " (every " << layout.hop << " frames of " << args.positionals().size() << " held-out capture(s))\n";
  if (layout.plant) std::cout << "both methods' gaps have their feet planted (--plant-feet)\n";
  print_row("", {"linear", "inpaint", "truth"});
  const bool n = gaps.has_nets;
  print_row("joint geodesic (deg)", {num(gaps.linear.joint_deg.mean(), 3), cell(n, gaps.inpaint.joint_deg.mean(), 3), "0"});
  print_row("root position (mm)", {num(gaps.linear.root_mm.mean(), 1), cell(n, gaps.inpaint.root_mm.mean(), 1), "0"});
  print_row("root heading (deg)", {num(gaps.linear.heading_deg.mean(), 2), cell(n, gaps.inpaint.heading_deg.mean(), 2), "0"});
  auto steps = [](const motion::Pooled& p) { return std::to_string(p.count); };
  print_row("foot skating (cm/s)", {num(cm_s(gaps.linear.skate_on_truth_mm_s), 2), cell(n, cm_s(gaps.inpaint.skate_on_truth_mm_s), 2),
                                    num(cm_s(gaps.truth.skate_mm_s), 2)});
  print_row("  on own contacts", {num(cm_s(gaps.linear.skate_mm_s), 2), cell(n, cm_s(gaps.inpaint.skate_mm_s), 2), num(cm_s(gaps.truth.skate_mm_s), 2)});
  print_row("  own contact steps", {steps(gaps.linear.skate_mm_s), n ? steps(gaps.inpaint.skate_mm_s) : "-", steps(gaps.truth.skate_mm_s)});
  print_row("jerk (m/s^3)", {num(gaps.linear.jerk_m_s3.mean(), 1), cell(n, gaps.inpaint.jerk_m_s3.mean(), 1), num(gaps.truth.jerk_m_s3.mean(), 1)});
  print_row("FID", {num(gaps.linear.fid, 2), cell(n, gaps.inpaint.fid, 2), num(gaps.truth.fid, 2)});

  if (max_dances >= 0) {
    const motion::MotionPack pack = motion::MotionPack::load(app::resolve_asset(args.get("--pack")));
    const std::vector<ExpertDance> dances = load_expert_dances(data);
    std::cerr << "eval-inpaint: real transitions of the expert dances\n";
    const TransitionEvaluation rt = evaluate_real_transitions(pack, dances, layout, &nets, feat, contact, max_dances);
    nlohmann::json r = {{"dances", rt.dances}, {"transitions", rt.transitions}, {"skipped_short", rt.skipped_short},
                        {"reference_segments", rt.reference_segments}};
    r.update(scores_json("linear", rt.linear, false, D));
    if (rt.has_nets) r.update(scores_json("inpaint", rt.inpaint, false, D));
    out["real_transitions"] = r;
    std::cout << "real transitions: " << rt.transitions << " between different CAUs in " << rt.dances
              << " expert dances stitched from the pack (" << rt.skipped_short << " too short for the window)\n";
    print_row("", {"linear", "inpaint"});
    print_row("foot skating (cm/s)", {num(cm_s(rt.linear.skate_mm_s), 2), cell(rt.has_nets, cm_s(rt.inpaint.skate_mm_s), 2)});
    print_row("  own contact steps", {steps(rt.linear.skate_mm_s), rt.has_nets ? steps(rt.inpaint.skate_mm_s) : "-"});
    print_row("jerk (m/s^3)", {num(rt.linear.jerk_m_s3.mean(), 1), cell(rt.has_nets, rt.inpaint.jerk_m_s3.mean(), 1)});
    print_row("FID", {num(rt.linear.fid, 2), cell(rt.has_nets, rt.inpaint.fid, 2)});
  }
  if (args.has("--dance")) {
    const motion::MotionPack pack = motion::MotionPack::load(app::resolve_asset(args.get("--pack")));
    const BeatAlignment ba = dance_beat_alignment(args.get("--dance"), pack, &nets);
    out["beat_alignment"] = {{"dance", args.get("--dance")},
                             {"transition", ba.transition},
                             {"feet", ba.feet},
                             {"dance_bas", ba.score},
                             {"shifted_grid_bas", ba.shifted_score},
                             {"chance_bas", ba.chance_score},
                             {"shift_s", ba.shift_s},
                             {"kinematic_beats", ba.kinematic_beats},
                             {"shifted_kinematic_beats", ba.shifted_kinematic_beats},
                             {"music_beats", ba.music_beats}};
    const TransitionEvaluation dt = evaluate_dance_transitions(args.get("--dance"), pack, layout, &nets, feat, contact);
    nlohmann::json d = {{"transitions", dt.transitions}, {"skipped_short", dt.skipped_short},
                        {"reference_segments", dt.reference_segments}};
    d.update(scores_json("linear", dt.linear, false, D));
    if (dt.has_nets) d.update(scores_json("inpaint", dt.inpaint, false, D));
    out["dance_transitions"] = d;
    std::cout << "transitions of " << args.get("--dance") << ": " << dt.transitions << " between different CAUs ("
              << dt.skipped_short << " too short for the window)\n";
    auto steps = [](const motion::Pooled& p) { return std::to_string(p.count); };
    print_row("", {"linear", "inpaint"});
    print_row("foot skating (cm/s)", {num(cm_s(dt.linear.skate_mm_s), 2), cell(dt.has_nets, cm_s(dt.inpaint.skate_mm_s), 2)});
    print_row("  own contact steps", {steps(dt.linear.skate_mm_s), dt.has_nets ? steps(dt.inpaint.skate_mm_s) : "-"});
    print_row("jerk (m/s^3)", {num(dt.linear.jerk_m_s3.mean(), 1), cell(dt.has_nets, dt.inpaint.jerk_m_s3.mean(), 1)});
    print_row("FID", {num(dt.linear.fid, 2), cell(dt.has_nets, dt.inpaint.fid, 2)});
    std::cout << "beat alignment (AIST++, sigma 0.05 s) of " << args.get("--dance") << ": " << num(ba.score, 3)
              << " (" << ba.kinematic_beats << " kinematic beats, " << ba.music_beats << " music beats); the same units on a grid shifted by "
              << num(ba.shift_s, 3) << " s: " << num(ba.shifted_score, 3) << "; beats at random: " << num(ba.chance_score, 3) << "\n";
  }
  if (!nets.loaded()) std::cout << "inpaint: " << nets_note << "\n";
  else if (!trained_at_gap) std::cout << "inpaint: " << nets_note << "\n";
  if (args.has("--curves"))
    write_file_atomic(args.get("--curves"),
                      transition_curves(held_out[0], layout, nets, args.get_int("--curves-window", 0, 1000000)).dump(1) + "\n");
  if (args.has("--json")) write_file_atomic(args.get("--json"), out.dump(1) + "\n");
  return 0;
}

}  // namespace

CHOREO_COMMAND("eval-inpaint", "score stage-2 transitions: linear blending beside the inpainting nets", run_eval_inpaint);
