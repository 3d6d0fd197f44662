// choreo: one binary, many subcommands (`choreo --help`, `choreo CMD --help`).
#include <unistd.h>

#include <cstdlib>
#include <cstring>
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

// Huge pages for the big buffers (decoded audio, spectrogram rows, model inputs). Where the kernel
// gives transparent huge pages only on request ("madvise", Debian's default), glibc's malloc asks
// for them only if its tunable says so, and reads tunables once at start-up: so choreo starts
// itself again, once, with the tunable set. Page faults on fresh memory were about a fifth of
// `choreo features`' CPU time (benchmarks/audio_speed.sh). Results do not depend on it;
// CHOREO_NO_HUGEPAGES=1 (or a GLIBC_TUNABLES that already names the tunable) skips it, and a failed
// exec just carries on.
static void prefer_huge_pages(char** argv) {
  if (std::getenv("CHOREO_NO_HUGEPAGES")) return;
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  if (tunables && std::strstr(tunables, "glibc.malloc.hugetlb")) return;
  const std::string value =
      std::string(tunables ? tunables : "") + (tunables && *tunables ? ":" : "") + "glibc.malloc.hugetlb=1";
  if (setenv("GLIBC_TUNABLES", value.c_str(), 1) != 0) return;
  execv("/proc/self/exe", argv);
}

int main(int argc, char** argv) {
  prefer_huge_pages(argv);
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
    // Errors found while parsing carry the usage text (ending in a newline); a check after parsing
    // (a value out of its range) is one line that still needs its newline.
    const std::string what = e.what();
    std::cerr << "choreo " << args[0] << ": " << what << (what.empty() || what.back() != '\n' ? "\n" : "");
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
