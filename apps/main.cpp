// choreo: one binary, many subcommands (`choreo --help`, `choreo CMD --help`).
#include <iostream>
#include <new>
#include <string>

#include "apps/cli.h"

using choreo::cli::registry;

static void print_help() {
  std::cout << "usage: choreo COMMAND [options]\n\n"
               "choreo turns music into dance the way a choreographer does (ChoreoNet, Ye et al. 2020).\n\n"
               "commands:\n";
  for (const auto& [name, cmd] : registry()) std::cout << "  " << name << std::string(name.size() < 14 ? 14 - name.size() : 1, ' ') << cmd.summary << "\n";
  std::cout << "\nRun `choreo COMMAND --help` for a command's options.\n";
}

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty()) {
    print_help();
    return 2;
  }
  if (args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
    print_help();
    return 0;
  }
  auto it = registry().find(args[0]);
  if (it == registry().end()) {
    std::cerr << "choreo: unknown command '" << args[0] << "'\n\n";
    print_help();
    return 2;
  }
  std::vector<std::string> rest(args.begin() + 1, args.end());
  try {
    return it->second.run(rest);
  } catch (const choreo::cli::UsageError& e) {
    std::cerr << "choreo " << args[0] << ": " << e.what();
    return 2;
  } catch (const std::bad_alloc&) {
    std::cerr << "choreo " << args[0] << ": error: out of memory (an input is far larger than expected, or damaged)\n";
    return 1;
  } catch (const std::exception& e) {
    // Our errors say "<file>: <problem>". A bare library text ("stoi", "std::bad_array_new_length")
    // means an input reached a conversion unchecked: say so in words rather than print it alone.
    const std::string what = e.what();
    if (what.find(' ') == std::string::npos)
      std::cerr << "choreo " << args[0] << ": error: an input could not be read (unexpected failure in " << what
                << "; please report the command)\n";
    else
      std::cerr << "choreo " << args[0] << ": error: " << what << "\n";
    return 1;
  }
}
