// The stage-1 training options that `train-cau` and `eval-cau` share, declared and read in one
// place so both commands train the same way from the same flags.
#pragma once
#include "apps/cli.h"
#include "apps/method/stage1.h"
#include "nn/cau_predictor.h"

namespace choreo::app {

struct Stage1Recipe {
  method::Stage1TrainOptions train;
  nn::CAUPredictorOptions model;  // vocab is set from the data
  int length = 32;
};

void add_stage1_recipe_options(cli::Args& args);
Stage1Recipe read_stage1_recipe(const cli::Args& args);

}  // namespace choreo::app
