// Registry of `choreo mocap` subcommands (each in its own apps/cmd_mocap_*.cpp).
#pragma once
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace choreo::cli {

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
