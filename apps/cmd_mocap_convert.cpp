// `choreo mocap convert IN.c3d -o OUT.bvh [--start F --end F]`: solve the skeleton of one capture
// and export it as BVH. Frames count from 0 at the first stored frame; --end is exclusive.
#include <iostream>

#include "apps/cli.h"
#include "apps/cmd_mocap.h"
#include "motion/bvh.h"
#include "motion/quat.h"
#include "motion/solver.h"

namespace {
using namespace choreo;

int run_convert(const std::vector<std::string>& argv) {
  cli::Args args("mocap convert", "Solve the skeleton of a C3D capture and write it as BVH (Y-up, cm, ZXY, degrees).");
  args.positional("IN.c3d", "the marker capture")
      .option("-o", "OUT.bvh", "output BVH file")
      .option("--start", "F", "first frame (0 = the first stored frame)", "0")
      .option("--end", "F", "end frame, exclusive (default: the last frame + 1)")
      .option("--order", "XYZ", "Euler rotation order written to the BVH", "ZXY");
  if (!args.parse(argv)) return 0;
  if (!args.has("-o")) throw cli::usage_error(args, "missing -o OUT.bvh");
  const std::string in = args.positionals()[0], out = args.get("-o");
  motion::BvhOptions bo;
  bo.order = args.get("--order");
  int start = 0, end_opt = -1;
  try {
    motion::from_euler_check(bo.order);
    start = args.get_int("--start", 0, 100000000);
    if (args.has("--end")) end_opt = args.get_int("--end", 1, 100000000);
  } catch (const cli::UsageError& e) {
    throw cli::usage_error(args, e.what());
  } catch (const std::invalid_argument& e) {
    throw cli::usage_error(args, std::string("option --order: ") + e.what());
  }
  motion::SolvedCapture s = motion::solve_c3d(in);
  const int F = s.motion.frames();
  const int end = end_opt > 0 ? end_opt : F;
  if (end > F) throw cli::usage_error(args, "option --end: " + std::to_string(end) + " is past the capture's " + std::to_string(F) + " frames");
  if (start >= end) throw cli::usage_error(args, "option --start: " + std::to_string(start) + " must be below --end " + std::to_string(end));
  for (const auto& g : s.long_gaps) {
    if (g.filled_by.rfind("absent", 0) == 0)
      std::cerr << "warning: " << in << ": marker " << g.marker << " is " << g.filled_by << "\n";
    else
      std::cerr << in << ": long gap in marker " << g.marker << " frames " << g.first << ".." << g.last << " (filled: " << g.filled_by << ")\n";
  }
  if (s.rejected_samples > 0) std::cerr << in << ": " << s.rejected_samples << " glitched marker samples dropped and refilled\n";
  motion::write_bvh(out, s.motion.slice(start, end - start), bo);
  double worst = 0;
  for (const auto& e : s.fk_error) worst = std::max(worst, e.max_mm);
  std::cerr << "wrote " << out << ": " << end - start << " frames at " << s.motion.fps << " fps, " << s.motion.joints()
            << " joints (FK check: worst joint error " << worst << " mm)\n";
  return 0;
}

cli::MocapRegistrar reg("convert", "solve a C3D capture's skeleton and write BVH", run_convert);
}  // namespace
