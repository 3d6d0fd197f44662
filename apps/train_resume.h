// The resumable training commands' shared flags and plumbing: `--checkpoint FILE` (default: the
// output path plus ".ckpt"), `--checkpoint-every N` steps and `--resume FILE`. A checkpoint keeps
// the command line its run started with, so `--resume FILE` alone (with --threads, which never
// changes a result) continues the same run; after the final weights are written the checkpoint is
// removed.
#pragma once
#include <string>
#include <vector>

#include "apps/cli.h"
#include "apps/method/resumable.h"

namespace choreo::app {

void add_checkpoint_options(cli::Args& args, const std::string& default_every);

// With --resume FILE in argv: the command line saved in FILE, then "--resume FILE" and any --threads
// given now. Without it: argv unchanged. Throws UsageError when other options stand beside --resume,
// and "<FILE>: …" when FILE is not a checkpoint of `command`.
std::vector<std::string> resumed_command_line(const std::string& command, const std::vector<std::string>& argv);

// Where and how often to checkpoint, from the parsed flags; the command line (less --threads and
// --resume) goes into every checkpoint. Warns when a run would overwrite an earlier run's checkpoint.
method::CheckpointPlan checkpoint_plan(const cli::Args& args, const std::string& command,
                                       const std::vector<std::string>& argv, const std::string& output);

// Called once the final output is in place: the checkpoint is no longer needed.
void remove_checkpoint(const method::CheckpointPlan& plan);

}  // namespace choreo::app
