// What every training stage shares: where it writes, how long it runs and how it resumes.
// Each stage's options derive from it and set their own defaults (trainer.h, codec_trainer.h,
// aggregation/train/v2vnet_trainer.h); the training loop (training_loop.h) runs by it and
// `v2v train` sets it for any stage (aggregation/train/train_stage.h). Torch-free.
#pragma once

#include <cstdint>
#include <string>

namespace v2v::perception {

struct TrainRunOptions {
  std::string out_dir;         // model.pt, checkpoint.pt, train_log.jsonl
  int steps = 1000;
  int batch = 4;               // samples per step
  double lr = 1e-3;            // initial rate (cosine decay to 5 %)
  uint64_t seed = 1;           // data and initialisation
  int checkpoint_every = 100;
  bool resume = false;         // continue from out_dir/checkpoint.pt
  int threads = 2;             // torch threads
  double time_budget_s = 0.0;  // > 0: stop (with a checkpoint) when exceeded
  int max_steps_this_run = 0;  // > 0: stop (with a checkpoint) after this many steps; resume continues
};

}  // namespace v2v::perception
