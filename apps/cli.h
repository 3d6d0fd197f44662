// The `choreo` command's plumbing: a registry of subcommands and a small argument parser.
// Every subcommand lives in its own apps/cmd_*.cpp and registers itself with CHOREO_COMMAND.
#pragma once
#include <functional>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace choreo::cli {

// Thrown for bad usage: main prints the message and the command's usage, exits 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Declarative options: add them, then parse(argv). `--help` is always understood.
class Args {
 public:
  Args(std::string command, std::string synopsis) : command_(std::move(command)), synopsis_(std::move(synopsis)) {}
  Args& flag(const std::string& name, const std::string& help);
  Args& option(const std::string& name, const std::string& metavar, const std::string& help,
               const std::string& default_value = "");
  Args& positional(const std::string& metavar, const std::string& help, bool many = false, bool required = true);
  // Declares `--threads N` (OpenMP threads, 1..256); parse() then sets the thread count itself.
  Args& threads(const std::string& default_value, const std::string& help = "OpenMP threads");

  // Returns false if --help was given (usage already printed to stdout).
  bool parse(const std::vector<std::string>& argv);

  bool has(const std::string& name) const;  // flag given, or option given explicitly
  std::string get(const std::string& name) const;
  int get_int(const std::string& name, int lo, int hi) const;       // range-checked
  double get_double(const std::string& name, double lo, double hi) const;
  const std::vector<std::string>& positionals() const { return pos_values_; }
  std::string usage() const;

 private:
  bool parse_impl(const std::vector<std::string>& argv);
  struct Opt { std::string name, metavar, help, def; bool is_flag; };
  struct Pos { std::string metavar, help; bool many, required; };
  std::string command_, synopsis_;
  std::vector<Opt> opts_;
  std::vector<Pos> pos_;
  std::map<std::string, std::string> values_;
  std::vector<std::string> pos_values_;
  bool sets_threads_ = false;
};

struct Command {
  std::string name;
  std::string summary;
  std::function<int(const std::vector<std::string>& argv)> run;  // argv excludes the command name
};

std::map<std::string, Command>& registry();

struct Registrar {
  Registrar(std::string name, std::string summary, std::function<int(const std::vector<std::string>&)> run) {
    registry()[name] = Command{name, std::move(summary), std::move(run)};
  }
};

}  // namespace choreo::cli

#define CHOREO_CONCAT2(a, b) a##b
#define CHOREO_CONCAT(a, b) CHOREO_CONCAT2(a, b)
#define CHOREO_COMMAND(name, summary, fn) \
  static ::choreo::cli::Registrar CHOREO_CONCAT(choreo_cmd_, __LINE__)(name, summary, fn)
