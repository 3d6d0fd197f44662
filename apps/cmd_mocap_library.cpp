// `choreo mocap library --data DIR -o PACK`: build the CAU motion pack from the ChoreoNet data
// (movement_interval.csv, raw_c3d/, choreography/). Lists the CAUs without motion on stderr.
#include <iostream>

#include "apps/cli.h"
#include "apps/cmd_mocap.h"
#include "motion/motion_pack.h"

namespace {
using namespace choreo;

int run_library(const std::vector<std::string>& argv) {
  cli::Args args("mocap library", "Build the CAU motion pack (index.json + quantised clips) from the ChoreoNet data folder.");
  args.option("--data", "DIR", "folder with movement_interval.csv, raw_c3d/ and choreography/")
      .option("-o", "PACK", "output pack folder")
      .flag("--require-all", "fail if a CAU's capture is missing (default: list it as having no motion)");
  if (!args.parse(argv)) return 0;
  if (!args.has("--data")) throw cli::usage_error(args, "missing --data DIR");
  if (!args.has("-o")) throw cli::usage_error(args, "missing -o PACK");
  motion::LibraryOptions lo;
  lo.require_all = args.has("--require-all");
  lo.progress = [](const std::string& s) { std::cerr << "library: " << s << "\n"; };
  const motion::CauLibrary lib = motion::build_cau_library(args.get("--data"), lo);
  for (const auto& w : lib.warnings) std::cerr << "warning: " << w << "\n";
  for (const auto& n : lib.no_motion) std::cerr << "no motion: " << n.tag << ": " << n.reason << "\n";
  const auto st = motion::write_motion_pack(lib, args.get("-o"),
                                            "Derived by `choreo mocap library` from the ChoreoNet dataset (Ye et al., ACM MM 2020, "
                                            "github.com/abcyzj/ChoreoNet): raw Vicon C3D captures solved to a 21-joint skeleton.");
  std::cerr << "wrote " << args.get("-o") << ": " << st.clips << " CAUs with motion, " << st.frames << " frames, " << st.bytes << " bytes (";
  for (size_t i = 0; i < st.files.size(); ++i) std::cerr << (i ? ", " : "") << st.files[i].first << " " << st.files[i].second;
  std::cerr << "); " << lib.no_motion.size() << " CAUs without motion\n";
  return 0;
}

cli::MocapRegistrar reg("library", "build the CAU motion pack from the dataset", run_library);
}  // namespace
