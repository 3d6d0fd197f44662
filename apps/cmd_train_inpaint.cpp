// `choreo train-inpaint`: trains the two stage-2 inpainting sub-models (joint rotations with the
// geodesic loss, root with L1) on 192-frame windows of the solved captures, and reports how they
// compare with linear blending on a held-out capture.
#include <charconv>
#include <iostream>

#include "apps/cli.h"
#include "apps/train_resume.h"
#include "apps/method/stage2.h"
#include "apps/method/stage2_weights.h"

using namespace choreo;
using namespace choreo::method;

namespace {

int run_train_inpaint(const std::vector<std::string>& given) {
  const std::vector<std::string> argv = app::resumed_command_line("train-inpaint", given);
  cli::Args args("train-inpaint",
                 "Train the stage-2 inpainting nets (Adam) on windows of every capture in DATA/raw_c3d;\n"
                 "the capture named by --val is held out and scored against linear blending.");
  args.option("--data", "DIR", "the ChoreoNet data folder (with raw_c3d/)", "../shared/data/choreonet")
      .option("-o", "PREFIX", "writes PREFIX_joint.safetensors and PREFIX_root.safetensors", "inpaint")
      .option("--steps", "N", "training steps (0 with --root-model ridge: the fit alone, the joint net as initialised; "
              "with --zero-init that is the blend's joints)", "300")
      .option("--batch", "N", "windows per step", "16")
      .option("--lr", "X", "Adam learning rate", "0.001")
      .option("--seed", "S", "seed of initialisation and window sampling", "0")
      .option("--plan", "PLAN", "U-Net channel plan: flat32 or 32-64-128-256", "flat32")
      .option("--val", "NAME", "capture held out for validation", "19")
      .option("--exclude", "NAMES", "comma-separated captures not read at all (e.g. the one you report on)", "")
      .option("--gap", "W", "gap length in frames (windows are W + 128 frames)", "64")
      .option("--gap-input", "MODE", "what the nets see in the gap: zeroed (the paper) or blend", "zeroed")
      .option("--loss-region", "R", "where the losses apply: window (the paper) or gap", "window")
      .option("--init", "I", "weights: default (PyTorch's) or he (kaiming_uniform_ for ReLU, zero biases)", "default")
      .flag("--zero-init", "start the last frame-decoder layer at zero (the pair starts at the blend)")
      .flag("--mirror", "add each training capture's left-right mirror image")
      .option("--ablation", "A", "the paper's Table 3: none, no-frame-codec (U-Net on the parameters) or one-net "
              "(one net for joints and root; its figures are printed, no weights written)", "none")
      .flag("--overfit-one-batch", "the diagnostic: every step trains on the first batch")
      .option("--path-weight", "X", "weight of the root-path loss (cm, as the gap is written back)", "0")
      .option("--foot-weight", "X", "weight of the foot-position loss through forward kinematics (cm)", "0")
      .option("--velocity-weight", "X", "weight of the L1 loss on both nets' frame-to-frame output differences", "0")
      .option("--foot-velocity-weight", "X", "weight of the foot-displacement loss through forward kinematics (cm/frame)", "0")
      .option("--residual-sigma", "F", "low-pass the nets' residual in time by a Gaussian of F frames (0: off)", "0")
      .option("--root-model", "M", "the root sub-model: unet (trained) or ridge (fitted in closed form first)", "unet")
      .option("--ridge-lambda", "X", "the ridge penalty on standardised features (auto: chosen by validation "
              "across the training captures)", "auto")
      .option("--ridge-context", "C", "context frames each side of the gap that the ridge root reads (1-64)",
              std::to_string(RootRidgeOptions{}.context))
      .option("--ridge-modes", "K", "the ridge root's correction keeps its K slowest sine shapes over the gap",
              std::to_string(RootRidgeOptions{}.modes))
      .option("--schedule", "S", "learning rate: constant or plateau (halve after --patience flat intervals)", "constant")
      .option("--patience", "N", "evaluation intervals without a 1% better training loss before the rate halves", "4")
      .option("--eval-every", "N", "steps between evaluations of the curves (0: none)", "0")
      .option("--log", "FILE", "write one JSON line per evaluation: train/val errors as ratios to the blend")
      .threads("2", "OpenMP threads (results are identical at any count)");
  app::add_checkpoint_options(args, "100");
  if (!args.parse(argv)) return 0;
  InpaintTrainOptions opt;
  opt.steps = args.get_int("--steps", 0, 10000000);
  opt.batch = args.get_int("--batch", 1, 4096);
  opt.lr = args.get_double("--lr", 1e-7, 10);
  opt.seed = static_cast<std::uint64_t>(args.get_int("--seed", 0, 2147483647));
  opt.plan = args.get("--plan");
  if (opt.plan != "flat32" && opt.plan != "32-64-128-256") throw cli::UsageError("--plan must be flat32 or 32-64-128-256");
  opt.gap = args.get_int("--gap", 2, 4096);
  opt.gap_input = args.get("--gap-input");
  opt.loss_region = args.get("--loss-region");
  opt.zero_init = args.has("--zero-init");
  opt.init = args.get("--init");
  opt.mirror = args.has("--mirror");
  opt.overfit_one_batch = args.has("--overfit-one-batch");
  const std::string ablation = args.get("--ablation");
  if (ablation != "none" && ablation != "no-frame-codec" && ablation != "one-net")
    throw cli::UsageError("--ablation must be none, no-frame-codec or one-net");
  opt.frame_codec = ablation != "no-frame-codec";
  opt.sub_models = ablation != "one-net";
  opt.path_weight = args.get_double("--path-weight", 0, 1e6);
  opt.foot_weight = args.get_double("--foot-weight", 0, 1e6);
  opt.velocity_weight = args.get_double("--velocity-weight", 0, 1e6);
  opt.foot_velocity_weight = args.get_double("--foot-velocity-weight", 0, 1e6);
  opt.residual_sigma = args.get_double("--residual-sigma", 0, 32);
  opt.root_model = args.get("--root-model");
  if (opt.steps == 0 && opt.root_model != "ridge") throw cli::UsageError("--steps 0 trains nothing: only a ridge root is fitted without steps");
  if (args.get("--ridge-lambda") != "auto") opt.ridge_lambda = args.get_double("--ridge-lambda", 0, 1e6);
  opt.ridge_context = args.get_int("--ridge-context", 1, 64);
  opt.ridge_modes = args.get_int("--ridge-modes", 1, 100000);
  opt.schedule = args.get("--schedule");
  opt.patience = args.get_int("--patience", 0, 1000000);
  opt.eval_every = args.get_int("--eval-every", 0, 10000000);
  opt.log_path = args.get("--log");
  if (!opt.log_path.empty() && opt.eval_every == 0) throw cli::UsageError("--log needs --eval-every N");
  try {
    opt.validate();
  } catch (const std::invalid_argument& e) {
    throw cli::UsageError(std::string(e.what()).substr(std::string("train-inpaint: ").size()));
  }
  std::vector<std::string> exclude;
  for (size_t at = 0; !args.get("--exclude").empty() && at != std::string::npos;) {
    const std::string list = args.get("--exclude");
    const size_t comma = list.find(',', at);
    const std::string name = list.substr(at, comma == std::string::npos ? std::string::npos : comma - at);
    if (name.empty()) throw cli::UsageError("--exclude: an empty capture name");
    if (name == args.get("--val")) throw cli::UsageError("--exclude: " + name + " is the --val capture");
    exclude.push_back(name);
    at = comma == std::string::npos ? comma : comma + 1;
  }
  const std::string prefix = args.get("-o");
  opt.checkpoint = app::checkpoint_plan(args, "train-inpaint", argv, prefix);
  std::vector<motion::Motion> train, val;
  load_captures(args.get("--data") + "/raw_c3d", args.get("--val"), &train, &val, exclude);
  if (val.empty()) std::cerr << "train-inpaint: warning: no capture named " << args.get("--val") << ", no validation\n";
  InpaintModels models;
  InpaintReport r = train_inpaint(models, train, val, opt);
  auto num = [](double v) { return std::to_string(v); };
  auto shortest_text = [](double v) {
    char buf[64];
    return std::string(buf, std::to_chars(buf, buf + sizeof buf, v).ptr);
  };
  auto figures = [&] {
    return "held-out gaps (" + std::to_string(r.val_windows) + " windows of " + std::to_string(opt.gap) +
           " frames), inpainted vs linear blend: joint " + num(r.val_inpaint.joint_deg) + " vs " + num(r.val_linear.joint_deg) +
           " deg; root " + num(r.val_inpaint.root_mm) + " vs " + num(r.val_linear.root_mm) + " mm; feet " +
           num(r.val_inpaint.foot_mm) + " vs " + num(r.val_linear.foot_mm) + " mm\n";
  };
  if (models.single) {
    app::remove_checkpoint(opt.checkpoint);
    std::cout << "the one-net ablation after " << r.steps << " steps (no weights written)\n" << figures();
    return 0;
  }
  // The recipe travels with the weights, so a file says how it was trained (every option that
  // changes what is learned; numbers in their shortest text that reads back exactly).
  save_inpaint_models(models, prefix,
                      {{"model", "InpaintNet"}, {"seed", std::to_string(opt.seed)}, {"steps", std::to_string(r.steps)},
                       {"batch", std::to_string(opt.batch)}, {"plan", opt.plan}, {"gap", std::to_string(opt.gap)},
                       {"lr", shortest_text(opt.lr)}, {"init", opt.init}, {"zero_init", opt.zero_init ? "1" : "0"},
                       {"mirror", opt.mirror ? "1" : "0"}, {"ablation", ablation}, {"loss_region", opt.loss_region},
                       {"path_weight", shortest_text(opt.path_weight)}, {"foot_weight", shortest_text(opt.foot_weight)},
                       {"velocity_weight", shortest_text(opt.velocity_weight)},
                       {"foot_velocity_weight", shortest_text(opt.foot_velocity_weight)},
                       {"schedule", opt.schedule}, {"patience", std::to_string(opt.patience)},
                       {"ridge_lambda", args.get("--ridge-lambda")},
                       {"ridge_context", std::to_string(opt.ridge_context)}, {"ridge_modes", std::to_string(opt.ridge_modes)},
                       {"val_capture", args.get("--val")}, {"excluded_captures", args.get("--exclude")},
                       {"val_windows", std::to_string(r.val_windows)},
                       {"val_deg_inpaint", num(r.val_inpaint.joint_deg)}, {"val_deg_linear", num(r.val_linear.joint_deg)},
                       {"val_root_mm_inpaint", num(r.val_inpaint.root_mm)}, {"val_root_mm_linear", num(r.val_linear.root_mm)},
                       {"val_foot_mm_inpaint", num(r.val_inpaint.foot_mm)}, {"val_foot_mm_linear", num(r.val_linear.foot_mm)}});
  app::remove_checkpoint(opt.checkpoint);
  std::cout << "wrote " << prefix << "_joint.safetensors and " << prefix << "_root.safetensors after " << r.steps
            << " steps\n" << figures();
  return 0;
}

}  // namespace

CHOREO_COMMAND("train-inpaint", "train the stage-2 inpainting nets on the solved captures", run_train_inpaint);
