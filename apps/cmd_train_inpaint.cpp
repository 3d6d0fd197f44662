// `choreo train-inpaint`: trains the two stage-2 inpainting sub-models (joint rotations with the
// geodesic loss, root with L1) on 192-frame windows of the solved captures, and reports how they
// compare with linear blending on a held-out capture.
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
      .option("--steps", "N", "training steps", "300")
      .option("--batch", "N", "windows per step", "16")
      .option("--lr", "X", "Adam learning rate", "0.001")
      .option("--seed", "S", "seed of initialisation and window sampling", "0")
      .option("--plan", "PLAN", "U-Net channel plan: flat32 or 32-64-128-256", "flat32")
      .option("--val", "NAME", "capture held out for validation", "19")
      .threads("2", "OpenMP threads (results are identical at any count)");
  app::add_checkpoint_options(args, "100");
  if (!args.parse(argv)) return 0;
  InpaintTrainOptions opt;
  opt.steps = args.get_int("--steps", 1, 10000000);
  opt.batch = args.get_int("--batch", 1, 4096);
  opt.lr = args.get_double("--lr", 1e-7, 10);
  opt.seed = static_cast<std::uint64_t>(args.get_int("--seed", 0, 2147483647));
  opt.plan = args.get("--plan");
  if (opt.plan != "flat32" && opt.plan != "32-64-128-256") throw cli::UsageError("--plan must be flat32 or 32-64-128-256");
  const std::string prefix = args.get("-o");
  opt.checkpoint = app::checkpoint_plan(args, "train-inpaint", argv, prefix);
  std::vector<motion::Motion> train, val;
  load_captures(args.get("--data") + "/raw_c3d", args.get("--val"), &train, &val);
  if (val.empty()) std::cerr << "train-inpaint: warning: no capture named " << args.get("--val") << ", no validation\n";
  InpaintModels models;
  InpaintReport r = train_inpaint(models, train, val, opt);
  auto num = [](double v) { return std::to_string(v); };
  save_inpaint_models(models, prefix,
                      {{"model", "InpaintNet"}, {"seed", std::to_string(opt.seed)}, {"steps", std::to_string(r.steps)},
                       {"batch", std::to_string(opt.batch)}, {"plan", opt.plan},
                       {"val_capture", args.get("--val")}, {"val_windows", std::to_string(r.val_windows)},
                       {"val_deg_inpaint", num(r.val_deg_inpaint)}, {"val_deg_linear", num(r.val_deg_linear)},
                       {"val_root_mm_inpaint", num(r.val_root_mm_inpaint)}, {"val_root_mm_linear", num(r.val_root_mm_linear)}});
  app::remove_checkpoint(opt.checkpoint);
  std::cout << "wrote " << prefix << "_joint.safetensors and " << prefix << "_root.safetensors after " << r.steps
            << " steps\nheld-out gaps (" << r.val_windows << " windows of 64 frames): joint error " << r.val_deg_inpaint
            << " deg inpainted vs " << r.val_deg_linear << " deg linear blend; root " << r.val_root_mm_inpaint
            << " mm vs " << r.val_root_mm_linear << " mm\n";
  return 0;
}

}  // namespace

CHOREO_COMMAND("train-inpaint", "train the stage-2 inpainting nets on the solved captures", run_train_inpaint);
