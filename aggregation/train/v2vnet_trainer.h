// V2VNet training stages (torch-free interface):
//   "v2vnet": the aggregation and the output network (initialised from the single-vehicle
//             one) trained jointly on synchronised inputs (every sender's sweep starts with
//             the receiver's); the number of connected senders per example is drawn
//             uniformly from [0, min(c, 6)]; optionally warm-started (--init) from a model
//             of the same config, or of the same config without the sender geometry;
//             the LiDAR backbone is the frozen single-vehicle one (or, continuing a
//             "joint" model, that model's own, kept frozen), so every vehicle's z is
//             computed once into an in-memory cache of examples and a step costs only the
//             fusion and the output network (the 2-core budget);
//   "joint":  the paper's joint fine-tune: backbone + aggregation + output network, from a
//             "v2vnet" model (--init) and the single-vehicle backbone, same inputs; the
//             cache holds each vehicle's BEV occupancy (bit-packed, 320 KB a vehicle) and
//             every step runs the backbone forward and backward; the model file then
//             carries its own backbone (fused_pnp.h) and also is written as a
//             single-vehicle-format backbone.pt (its backbone and output network) for the
//             codec stage's --backbone;
//   "delay":  only the delay-compensation CNN, senders' sweeps start U(0, 0.1 s) earlier,
//             everything else frozen (initialised from a "v2vnet" or "joint" model; z from
//             that model's backbone);
//   v2vnet and delay may see senders' z as a receiver does (--sender-codec): a hashed share
//             of the cached senders' z is replaced by Decode(Encode(z)) of that learned
//             codec (its sparse form with a byte budget), so the aggregation learns to fuse
//             what arrives (issue 28: cells a one-packet message did not send);
//   "lidar":  LiDAR Fusion's detector trained for its input: the single-vehicle network
//             (backbone + output network, from --backbone) fine-tuned on the receiver's
//             sweeps merged with 0..6 senders' (drawn per example; their current sweep
//             Draco-coded and decoded, as on the wire; exact poses, synchronised); the
//             cache holds the merged BEV occupancy, bit-packed; model.pt is in the
//             single-vehicle format (LoadPnpNet), what `v2v eval`'s and the fleet's
//             LiDAR Fusion run.
// The cache is a pure function of (seed, options); resume rebuilds it and continues from
// out_dir/checkpoint.pt exactly.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "core/status.h"
#include "perception/bev_grid.h"
#include "perception/train/train_run_options.h"
#include "sim/sim_config.h"

namespace v2v::aggregation {

struct FusionTrainOptions : perception::TrainRunOptions {
  FusionTrainOptions() { steps = 1500, batch = 4, lr = 1e-3, seed = 11, checkpoint_every = 50; }
  std::string stage = "v2vnet";   // or "joint", "delay", "lidar"
  std::string backbone_weights;   // single-vehicle model.pt (backbone, and the head's init)
  std::string init;               // "delay", "joint": the model.pt to start from; "v2vnet":
                                  // optional warm start (may lack the sender geometry)
  double head_lr_scale = 0.3;     // output network learns slower than the new aggregation
  double backbone_lr_scale = 0.3; // "joint", "lidar": the backbone's learning rate relative to lr
  double box_beta = 1.0;          // smooth-l1 threshold of the box loss (perception::PnpLoss)
  bool iou_aware_score = false;   // the score learns its box's IoU (perception::PnpLoss, issue 22)
  double weight_ema = 0;          // > 0: model.pt holds this decay's moving average of the
                                  // trained weights (perception/train/weight_average.h);
                                  // model_last.pt the last ones; checkpoint.pt both
  int cache_examples = 1200;
  int frames_per_snippet = 6;
  int max_senders = 6;
  double max_delay_s = 0.1;       // "delay" stage
  int z_channels = 64;
  int rounds = 2;
  int state_extra = 16;
  int message_channels = 64;
  bool full_graph = false;
  bool sender_geometry = true;    // v2vnet (the delay stage keeps --init's)
  int draco_bits = 11;            // "lidar": the senders' sweeps' Draco position bits (as `v2v eval`)
  std::string sender_codec;       // v2vnet, delay: learned codec model.pt the senders' z go through
  int sender_codec_budget = 0;    // its byte budget (0: the dense form)
  double sender_codec_share = 0.5;  // share of cached senders coded (the rest stay raw z)
};

struct FusionTrainProgress {
  std::string phase;  // "cache" or "train"
  int done = 0, total = 0;
  double loss = 0, samples_per_s = 0, elapsed_s = 0;
};

struct FusionTrainResult {
  int steps_done = 0;
  bool finished = false;
  double final_loss = 0, seconds = 0, cache_seconds = 0;
  int cache_examples = 0;
  double mean_senders = 0;
};

StatusOr<FusionTrainResult> TrainFusion(const sim::SimConfig& c, const perception::BevGrid& g, const FusionTrainOptions& o,
                                        const std::function<void(const FusionTrainProgress&)>& progress = nullptr);

}  // namespace v2v::aggregation
