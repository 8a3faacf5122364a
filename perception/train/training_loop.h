// The loop every training stage runs (pretrain, codec, the fusion stages): from the step a
// resumed checkpoint holds to `steps`, or until the time budget or max_steps_this_run ends
// this run (resumable: the caller checkpoints at the end either way). Each step's learning
// rate follows a cosine from every parameter group's base rate down to 5 % of it; every 10
// steps one train_log.jsonl line (the stage's fields plus step, loss, loss_ema, samples_per_s,
// elapsed_s); a checkpoint every checkpoint_every steps. Torch in this header: include only
// from training .cc files.
#pragma once

#include <torch/torch.h>

#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/status.h"
#include "perception/train/train_run_options.h"

namespace v2v::perception {

struct TrainingLoopOptions {
  int steps = 0;
  int batch = 1;  // samples per step (for samples_per_s)
  double time_budget_s = 0;   // > 0: stop after this long
  int max_steps_this_run = 0; // > 0: stop after this many steps
  int checkpoint_every = 100;
  std::string log_path;       // train_log.jsonl, appended ("" = none)
  // Each parameter group's base rate, read before a checkpoint is loaded (GroupRates): a
  // loaded optimiser holds the decayed rate of its last step.
  std::vector<double> base_lr;
};

std::vector<double> GroupRates(torch::optim::Optimizer& opt);
// A stage's loop: its run options, OUT/train_log.jsonl, `opt`'s rates as they are now (call
// before loading a checkpoint).
TrainingLoopOptions LoopOptionsOf(const TrainRunOptions& o, torch::optim::Optimizer& opt);

struct TrainingStep {
  double loss = 0;     // this step's (the loop keeps its moving average)
  nlohmann::json log;  // the stage's own train_log.jsonl fields for this step
};

struct TrainingTick {
  int step = 0, total = 0;  // step: done, counting this one
  double loss_ema = 0, samples_per_s = 0, elapsed_s = 0;
};

struct TrainingLoopResult {
  int steps_done = 0;
  bool finished = false;  // reached `steps`
  double loss_ema = 0, seconds = 0;
};

// `one_step(step, lr_scale)`: one optimiser step at `step` (0-based; the rates are set);
// `on_step` after it (progress); `checkpoint(step)` every checkpoint_every steps. The first
// error of either ends the loop.
StatusOr<TrainingLoopResult> RunTrainingLoop(const TrainingLoopOptions& o, torch::optim::Optimizer& opt, int start_step,
                                             const std::function<StatusOr<TrainingStep>(int step, double lr_scale)>& one_step,
                                             const std::function<void(const TrainingTick&)>& on_step,
                                             const std::function<Status(int step)>& checkpoint);

}  // namespace v2v::perception
