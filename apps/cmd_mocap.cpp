// `choreo mocap ...`: the motion-capture tools. Subcommands: convert (C3D -> BVH), fk-report (FK
// check of the solve over captures), library (build the CAU motion pack), stitch (CAU list + beat
// times -> one BVH dance). Each subcommand lives in its own apps/cmd_mocap_*.cpp and registers here.
#include "apps/cmd_mocap.h"

#include <iostream>

#include "apps/cli.h"

namespace choreo::cli {

std::map<std::string, MocapSubcommand>& mocap_subcommands() {
  static std::map<std::string, MocapSubcommand> m;
  return m;
}

namespace {
int run_mocap(const std::vector<std::string>& argv) {
  auto& subs = mocap_subcommands();
  auto help = [&](std::ostream& os) {
    os << "usage: choreo mocap SUBCOMMAND [options]\n\nMotion-capture tools (C3D markers -> skeleton -> BVH, CAU pack, stitching).\n\nsubcommands:\n";
    for (const auto& [name, s] : subs) os << "  " << name << std::string(name.size() < 12 ? 12 - name.size() : 1, ' ') << s.summary << "\n";
  };
  if (argv.empty()) {
    help(std::cerr);
    return 2;
  }
  if (argv[0] == "--help" || argv[0] == "-h") {
    help(std::cout);
    return 0;
  }
  auto it = subs.find(argv[0]);
  if (it == subs.end()) throw UsageError("unknown mocap subcommand '" + argv[0] + "'\n");
  return it->second.run(std::vector<std::string>(argv.begin() + 1, argv.end()));
}
}  // namespace

}  // namespace choreo::cli

CHOREO_COMMAND("mocap", "motion capture: convert C3D, build the CAU pack, stitch dances", choreo::cli::run_mocap);
