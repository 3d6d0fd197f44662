// See train_resume.h.
#include "apps/train_resume.h"

#include <sys/stat.h>

#include <cstdio>
#include <iostream>

#include <nlohmann/json.hpp>

#include "nn/checkpoint.h"

namespace choreo::app {

namespace {

// The value-taking options a resumed command line may carry besides the saved one.
bool is_resume_option(const std::string& name) { return name == "--resume" || name == "--threads"; }

std::string option_name(const std::string& token) { return token.substr(0, token.find('=')); }

// argv without --threads and --resume (and their values): what defines the run.
std::vector<std::string> defining_argv(const std::vector<std::string>& argv) {
  std::vector<std::string> out;
  for (size_t i = 0; i < argv.size(); ++i) {
    if (is_resume_option(argv[i])) {
      ++i;  // its value
      continue;
    }
    if (argv[i].compare(0, 2, "--") == 0 && is_resume_option(option_name(argv[i]))) continue;
    out.push_back(argv[i]);
  }
  return out;
}

}  // namespace

void add_checkpoint_options(cli::Args& args, const std::string& default_every) {
  args.option("--checkpoint", "FILE", "where to keep the training checkpoint (default: the output path + .ckpt)")
      .option("--checkpoint-every", "N", "steps between checkpoints (0: none)", default_every)
      .option("--resume", "FILE", "continue the run saved in this checkpoint (its configuration comes from it)");
}

std::vector<std::string> resumed_command_line(const std::string& command, const std::vector<std::string>& argv) {
  std::string file;
  std::vector<std::string> threads;
  bool resuming = false;
  for (const std::string& a : argv) {
    if (a == "--help" || a == "-h") return argv;  // the usage, whatever else was given
    if (option_name(a) == "--resume") resuming = true;
  }
  if (!resuming) return argv;
  for (size_t i = 0; i < argv.size(); ++i) {
    const std::string& a = argv[i];
    const std::string name = option_name(a);
    if (!is_resume_option(name))
      throw cli::UsageError("--resume takes the run's configuration from its checkpoint; only --threads may be given "
                            "beside it (not '" + a + "')");
    std::string value;
    if (a.find('=') != std::string::npos) {
      value = a.substr(a.find('=') + 1);
    } else {
      if (i + 1 >= argv.size()) throw cli::UsageError("option '" + name + "' needs a value");
      value = argv[++i];
    }
    if (name == "--resume") file = value;
    else threads = {"--threads", value};
  }
  const nn::CheckpointInfo info = nn::read_checkpoint_info(file);
  auto cmd = info.extra.find("command");
  auto saved = info.extra.find("argv");
  if (cmd == info.extra.end() || saved == info.extra.end())
    throw std::runtime_error(file + ": this checkpoint does not record the command line of its run");
  if (cmd->second != command)
    throw std::runtime_error(file + ": a checkpoint of `choreo " + cmd->second + "`, not of `choreo " + command + "`");
  std::vector<std::string> out;
  try {
    out = nlohmann::json::parse(saved->second).get<std::vector<std::string>>();
  } catch (const nlohmann::json::exception&) {
    throw std::runtime_error(file + ": the saved command line is not a list of strings");
  }
  out.push_back("--resume");
  out.push_back(file);
  out.insert(out.end(), threads.begin(), threads.end());
  return out;
}

method::CheckpointPlan checkpoint_plan(const cli::Args& args, const std::string& command,
                                       const std::vector<std::string>& argv, const std::string& output) {
  method::CheckpointPlan plan;
  plan.resume = args.has("--resume");
  plan.path = plan.resume ? args.get("--resume") : args.has("--checkpoint") ? args.get("--checkpoint") : output + ".ckpt";
  plan.every = args.get_int("--checkpoint-every", 0, 1000000000);
  plan.extra["command"] = command;
  plan.extra["argv"] = nlohmann::json(defining_argv(argv)).dump();
  struct stat st {};
  if (!plan.resume && plan.every > 0 && ::stat(plan.path.c_str(), &st) == 0)
    std::cerr << command << ": warning: " << plan.path << " holds an earlier run's checkpoint and will be overwritten "
              << "(continue that run with --resume " << plan.path << ")\n";
  return plan;
}

void remove_checkpoint(const method::CheckpointPlan& plan) {
  if (!plan.path.empty() && (plan.every > 0 || plan.resume)) std::remove(plan.path.c_str());
}

}  // namespace choreo::app
