// Registry of `choreo mocap` subcommands (each in its own apps/cmd_mocap_*.cpp).
#pragma once
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "apps/cli.h"

namespace choreo::cli {

// A usage error raised after parsing: the message, then the command's usage (as Args::parse does).
inline UsageError usage_error(const Args& args, const std::string& msg) { return UsageError(msg + "\n\n" + args.usage()); }

struct MocapSubcommand {
  std::string summary;
  std::function<int(const std::vector<std::string>&)> run;
};
std::map<std::string, MocapSubcommand>& mocap_subcommands();

struct MocapRegistrar {
  MocapRegistrar(const std::string& name, std::string summary, std::function<int(const std::vector<std::string>&)> run) {
    mocap_subcommands()[name] = MocapSubcommand{std::move(summary), std::move(run)};
  }
};

}  // namespace choreo::cli
