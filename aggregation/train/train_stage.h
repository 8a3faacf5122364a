// `v2v train --stage STAGE` as one call: the options every stage shares (steps, batch, rate,
// seed, threads, checkpoints, resume, time budget) applied over each stage's own defaults,
// then the stage — pretrain (perception/train/trainer.h), codec (codec_trainer.h) or a fusion
// stage (v2vnet, joint, delay, lidar: v2vnet_trainer.h) — with one progress shape.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>

#include "aggregation/train/v2vnet_trainer.h"
#include "core/status.h"
#include "perception/train/codec_trainer.h"
#include "perception/train/trainer.h"

namespace v2v::aggregation {

inline constexpr std::array<const char*, 6> kTrainStages{"pretrain", "codec", "v2vnet", "joint", "delay", "lidar"};

struct TrainStageRequest {
  std::string stage = "pretrain";
  std::string out_dir;  // "" = deploy/models/<stage>
  int steps = 0;        // 0 (and below): the stage's default
  int batch = 0;
  double lr = 0;
  uint64_t seed = 0;
  int threads = 2;
  int checkpoint_every = 100;  // the fusion stages checkpoint at least every 50 steps
  bool resume = false;
  double time_budget_min = 0;  // > 0: stop, checkpointed, after this many minutes
  int stop_after_steps = 0;  // > 0: stop, checkpointed, after this many steps of this run
  // pretrain: continue this model.pt; codec: start from this codec; joint, delay: the model to
  // start from ("" = the shipped chain's); v2vnet: optional warm start.
  std::string init;
  // codec, v2vnet, delay: the frozen single-vehicle network; joint: its starting point; lidar:
  // the network it fine-tunes.
  std::string backbone = "deploy/models/pretrain/model.pt";
  perception::CodecTrainOptions codec;  // the codec stage's own (lambda, task and object weights)
  FusionTrainOptions fusion;            // the fusion stages' own; its box_beta is pretrain's too
};

// What each stage runs with (tests; RunTrainStage uses them).
perception::TrainOptions PretrainOptionsOf(const TrainStageRequest& r);
perception::CodecTrainOptions CodecOptionsOf(const TrainStageRequest& r);
FusionTrainOptions FusionOptionsOf(const TrainStageRequest& r);

struct TrainStageProgress {
  std::string phase;  // "cache examples" (fusion stages, first) or "train <stage>"
  int done = 0, total = 0;
  std::string line;   // every 100 steps: the losses and speed, for a log line
};

// Runs the stage to its end (or budget); returns the summary line ("finished after N steps
// ...; model: DIR/model.pt"). Missing weights and unknown stages are errors before any work.
StatusOr<std::string> RunTrainStage(const sim::SimConfig& c, const perception::BevGrid& g, const TrainStageRequest& r,
                                    const std::function<void(const TrainStageProgress&)>& progress = nullptr);

}  // namespace v2v::aggregation
