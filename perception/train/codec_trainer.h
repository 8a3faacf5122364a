// Stage "codec": trains the learned feature codec (compression/learned) on the real z of the
// frozen pretrained backbone (the paper's last stage: backbone and output network frozen).
// Objective: rate + lambda * distortion, rate = estimated bits of the transmitted code (y and
// w) per z element, distortion = mean squared error between z and z_hat relative to the
// batch's mean z^2 (plus, with task_weight > 0, the frozen output network's P&P loss on
// z_hat against the ground truth). Same deterministic, resumable data stream as pretrain; checkpoints every
// `checkpoint_every` steps; the final model (with frozen CDF tables) goes to out_dir/model.pt.
// Torch-free interface.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "core/status.h"
#include "perception/bev_grid.h"
#include "perception/train/train_run_options.h"
#include "sim/sim_config.h"

namespace v2v::perception {

struct CodecTrainOptions : TrainRunOptions {
  CodecTrainOptions() { steps = 3000, batch = 8, lr = 1e-3, seed = 2; }
  std::string backbone_weights;  // pretrain model.pt
  double lambda = 1.0;
  // > 0 adds the frozen output network's detection + forecast loss on z_hat to the
  // distortion (task-aware codec); 0 is pure reconstruction.
  double task_weight = 0.0;
  // Reconstruction error weight of z cells on and next to objects (the detection targets,
  // dilated by one cell) relative to other cells: the output network reads objects there.
  double object_weight = 1.0;
  // > 0: train for the sparse form at this many bytes per message (HyperpriorNet::forward):
  // the synthesis learns to work from the cells the encoder keeps under the budget.
  double budget_bytes = 0;
  // The checkerboard context (compression/learned/hyperprior_net.h). From an --init without
  // it, the rest of the network starts from that model and the context at zero (no context).
  bool context = false;
  // Non-empty: initialise the codec from this model.pt / checkpoint.pt (fine-tuning a new
  // lambda from a trained codec); ignored when resuming.
  std::string init;
  int z_channels = 64;
  int y_channels = 32;
  int w_channels = 16;
  int pool_snippets = 0;
};

struct CodecTrainProgress {
  int step = 0, total = 0;
  double loss = 0, bytes_per_message = 0, rel_mse = 0, task = 0, samples_per_s = 0, elapsed_s = 0;
};

struct CodecTrainResult {
  int steps_done = 0;
  bool finished = false;
  double final_loss = 0, bytes_per_message = 0, rel_mse = 0, seconds = 0;
};

StatusOr<CodecTrainResult> TrainCodec(const sim::SimConfig& sim_config, const BevGrid& grid, const CodecTrainOptions& options,
                                      const std::function<void(const CodecTrainProgress&)>& progress = nullptr);

}  // namespace v2v::perception
