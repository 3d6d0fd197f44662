// See stage1_args.h.
#include "apps/stage1_args.h"

#include <sstream>

namespace choreo::app {

void add_stage1_recipe_options(cli::Args& args) {
  args.option("--epochs", "N", "training epochs", "40")
      .option("--batch", "N", "sequences per step", "8")
      .option("--length", "N", "CAU steps per training sequence", "32")
      .option("--lr", "X", "RMSprop learning rate", "0.001")
      .option("--weight-decay", "X", "RMSprop weight decay (L2)", "0")
      .option("--dropout", "P", "dropout on the music code, the unit embedding and the GRU output", "0")
      .option("--enc-channels", "A,B,...", "the music encoder's Conv1d channels", "32,32,64,64,64")
      .option("--hidden", "N", "GRU hidden size", "64")
      .flag("--transpose", "augment: roll the chroma by a random number of semitones per sequence")
      .option("--stretch", "X", "augment: read windows at a rate 1 ± X (e.g. 0.08)", "0")
      .option("--jitter", "S", "augment: move window centres by up to ± S seconds", "0")
      .option("--patience", "N", "early stopping: stop after N epochs without a better validation NLL (0 = off)", "0")
      .option("--seed", "S", "seed of initialisation and batch order", "0");
}

Stage1Recipe read_stage1_recipe(const cli::Args& args) {
  Stage1Recipe r;
  r.train.epochs = args.get_int("--epochs", 1, 100000);
  r.train.batch = args.get_int("--batch", 1, 1024);
  r.train.lr = args.get_double("--lr", 1e-7, 10);
  r.train.weight_decay = args.get_double("--weight-decay", 0, 10);
  r.train.transpose = args.has("--transpose");
  r.train.stretch = args.get_double("--stretch", 0, 0.5);
  r.train.jitter_s = args.get_double("--jitter", 0, 5);
  r.train.seed = static_cast<std::uint64_t>(args.get_int("--seed", 0, 2147483647));
  r.length = args.get_int("--length", 2, 1000);
  r.train.patience = args.get_int("--patience", 0, 100000);
  r.model.dropout = args.get_double("--dropout", 0, 0.95);
  r.model.hidden = args.get_int("--hidden", 1, 4096);
  r.model.enc_channels.clear();
  std::stringstream ss(args.get("--enc-channels"));
  for (std::string item; std::getline(ss, item, ',');) {
    size_t used = 0;
    int c = 0;
    try {
      c = std::stoi(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != item.size() || item.empty() || c < 1 || c > 4096)
      throw cli::UsageError("--enc-channels: '" + item + "' is not a channel count in [1, 4096]");
    r.model.enc_channels.push_back(c);
  }
  if (r.model.enc_channels.empty() || r.model.enc_channels.size() > 8)
    throw cli::UsageError("--enc-channels needs 1 to 8 layers");
  return r;
}

}  // namespace choreo::app
