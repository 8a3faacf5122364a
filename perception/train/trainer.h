// Stage "pretrain": trains backbone + output network on single-vehicle V2V-Sim samples
// (the paper's first stage), and evaluates No Fusion. Torch-free interface.
//
// Data: sample i is a pure function of (seed, i) — snippet, frame and SDV drawn from the
// train split by hashing — so a resumed run sees exactly the samples an uninterrupted one
// would. Each batch mixes four snippets. Checkpoints (model, optimiser, step) are written
// atomically every `checkpoint_every` steps and at the end (or when the time budget ends);
// `resume` continues from out_dir/checkpoint.pt.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "core/status.h"
#include "perception/bev_grid.h"
#include "perception/metrics.h"
#include "perception/train/train_run_options.h"
#include "sim/dataset.h"
#include "sim/sim_config.h"

namespace v2v::perception {

struct TrainOptions : TrainRunOptions {
  TrainOptions() { steps = 3000, batch = 4, lr = 2e-3, seed = 1; }
  int z_channels = 64;
  int pool_snippets = 0;       // > 0: draw samples from only this many train snippets (tests)
  int pool_frames = 0;         // > 0: only the first this many of each snippet's frames 5, 15, ... (tests)
  bool pool_recording_vehicle_only = false;  // tests: the recording vehicle as every sample's viewpoint
  // A continuation (the care V2VNet's chain got, for No Fusion and Output Fusion): start from
  // this single-vehicle model.pt instead of random weights; box_beta is the box loss's
  // smooth-l1 threshold (PnpLoss; pretraining used 1).
  std::string init;
  double box_beta = 1.0;
};

struct TrainProgress {
  int step = 0, total = 0;
  double loss = 0, cls = 0, box = 0, forecast = 0, samples_per_s = 0, elapsed_s = 0;
};

struct TrainResult {
  int steps_done = 0;
  bool finished = false;  // reached `steps` (false: stopped by the time budget)
  double final_loss = 0;
  double seconds = 0;
};

StatusOr<TrainResult> TrainPretrain(const sim::SimConfig& sim_config, const BevGrid& grid, const TrainOptions& options,
                                    const std::function<void(const TrainProgress&)>& progress = nullptr);

struct EvalOptions {
  std::string weights;  // model.pt
  sim::Split split = sim::Split::kTest;
  int snippets = 10;
  int frame_stride = 25;
  int max_frames_per_snippet = 0;  // > 0: only the first this many frames of each snippet
  int threads = 2;
  int z_channels = 64;
  // Sends z through a feature codec first (encode, decode, then the output network):
  // "none", "raw", "quantzstd" or "learned" (codec_weights: the codec model.pt).
  std::string codec = "none";
  std::string codec_weights;
};

struct EvalResult {
  Metrics all;          // every object in the region (SDVs excluded), incl. unseen ones
  Metrics seen_20;      // objects with > 20 points from the ego
  int frames = 0;
  double ms_voxelize = 0, ms_backbone = 0, ms_head = 0, ms_decode = 0;  // per frame
  double bytes_per_message = 0, ms_codec_encode = 0, ms_codec_decode = 0;  // per frame, when a codec is used
  std::vector<EvalFrame> frames_all;  // for dumping
};

StatusOr<EvalResult> EvaluateNoFusion(const sim::SimConfig& sim_config, const BevGrid& grid, const EvalOptions& options,
                                      const std::function<void(int, int)>& progress = nullptr);

}  // namespace v2v::perception
