// What the resumable trainers share: where their checkpoints go and how often, and the exact text
// forms of the numbers a training loop carries from one step to the next (a resumed run must end
// with the same bytes as one never stopped, so nothing may be rounded on the way through a file).
#pragma once
#include <map>
#include <string>

#include "nn/checkpoint.h"

namespace choreo::method {

struct CheckpointPlan {
  std::string path;  // empty: no checkpoints
  int every = 0;     // optimizer steps between checkpoints (0: none)
  bool resume = false;  // continue the run saved at `path`
  std::map<std::string, std::string> extra;  // the caller's configuration, kept in every checkpoint
  bool due(long step) const { return !path.empty() && every > 0 && step % every == 0; }
};

// Hexadecimal floating point ("%a"): reads back to the identical double.
std::string exact_text(double v);
// The value of `key` in the checkpoint's extras, as a double / integer; throws "<path>: …" if absent or malformed.
double extra_double(const nn::CheckpointInfo& info, const std::string& key, const std::string& path);
long extra_long(const nn::CheckpointInfo& info, const std::string& key, const std::string& path);

}  // namespace choreo::method
