#include "aggregation/train/train_settings.h"

#include <string>

namespace v2v::aggregation {

std::vector<Setting> TrainStageSettings(TrainStageRequest& r) {
  FusionTrainOptions& f = r.fusion;
  perception::CodecTrainOptions& c = r.codec;
  return {
      Setting("stage", "--stage",
              "pretrain (single-vehicle P&P network), codec (learned feature codec, backbone frozen), v2vnet (aggregation + output "
              "network, backbone frozen), joint (backbone + aggregation + output network, from a v2vnet model), delay (delay "
              "compensation only) or lidar (LiDAR Fusion's detector: the single-vehicle network fine-tuned on merged sweeps)",
              &r.stage)
          .OneOf(std::vector<std::string>(kTrainStages.begin(), kTrainStages.end())),
      Setting("out_dir", "--out", "output directory (model.pt, checkpoint.pt, train_log.jsonl, train_request.json); default "
              "deploy/models/STAGE", &r.out_dir),
      Setting("steps", "--steps", "optimiser steps (default: pretrain 3000, codec 3000, v2vnet/joint/delay/lidar 1500)", &r.steps)
          .Range(1, 1e7).Unset(0),
      Setting("batch", "--batch", "samples per step (default: pretrain 4, codec 8, v2vnet/joint/delay 4)", &r.batch).Range(1, 64).Unset(0),
      Setting("lr", "--lr", "initial learning rate, cosine decay (default: pretrain 2e-3, codec 1e-3, v2vnet/joint/delay 1e-3)", &r.lr)
          .Range(1e-12, 10).Unset(0),
      Setting("seed", "--seed", "data and initialisation seed (default: pretrain 1, codec 2, v2vnet/joint/delay 11)", &r.seed).Unset(0),
      Setting("threads", "--threads", "torch threads", &r.threads).Range(1, 64),
      Setting("checkpoint_every", "--checkpoint-every", "steps between checkpoints", &r.checkpoint_every).Range(1, 1e7),
      Setting("time_budget_min", "--time-budget-min", "stop (checkpointed) after this many minutes; --resume continues",
              &r.time_budget_min)
          .Range(0, 1e7),
      Setting("resume", "--resume", "continue from OUT/checkpoint.pt", &r.resume),
      Setting("stop_after_steps", "--stop-after-steps",
              "stop (checkpointed) after this many steps of this run, e.g. to reproduce a run a time budget ended", &r.stop_after_steps)
          .Range(1, 1e7).Unset(0),
      Setting("init", "--init",
              "pretrain: continue this single-vehicle model.pt (e.g. deploy/models/pretrain/model.pt with --box-beta); codec: start "
              "from this codec model.pt / checkpoint.pt (fine-tune another lambda); joint: the v2vnet model.pt (default "
              "deploy/models/v2vnet_long3); delay: the V2VNet model.pt to compensate (default deploy/models/sparse_aware); v2vnet: "
              "optional warm start from a V2VNet model.pt (one with its own backbone, from the joint stage, keeps it frozen)",
              &r.init),
      Setting("backbone", "--backbone",
              "codec, v2vnet, delay: frozen pretrained network (model.pt; codec: a joint model's backbone.pt for a codec matched to "
              "it); joint: the backbone's starting point; lidar: the network it fine-tunes",
              &r.backbone),
      Setting("lambda", "--lambda", "codec: distortion weight (rate + lambda * relative MSE)", &c.lambda).Range(1e-9, 1e9),
      Setting("task_weight", "--task-weight",
              "codec: weight of the frozen output network's loss on z_hat in the distortion (0: reconstruction only)", &c.task_weight)
          .Range(0, 1e9),
      Setting("object_weight", "--object-weight", "codec: reconstruction weight of cells on/next to objects vs others", &c.object_weight)
          .Range(1e-9, 1e9),
      Setting("codec_budget", "--codec-budget",
              "codec: train for the rate-targeted sparse form at this many bytes per message (1398: one packet); v2vnet/delay: the "
              "--sender-codec's budget; 0: the dense form",
              &c.budget_bytes)
          .Range(0, 65535),
      Setting("codec_context", "--codec-context",
              "codec: add the checkerboard context (the other half of y's cells coded given the anchor half; an --init without it "
              "starts the context at zero)",
              &c.context),
      Setting("rounds", "--rounds", "v2vnet: message-passing rounds L (also continuing --init: the rounds share their weights)", &f.rounds).Range(0, 8),
      Setting("full_graph", "--full-graph",
              "v2vnet: update every node each round (the paper's graph; O(N^2) messages) instead of the star around the receiver",
              &f.full_graph),
      Setting("sender_geometry", "--sender-geometry",
              "v2vnet: the message CNN's sender half is steered by the relative heading and sees each cell's sub-cell offset "
              "(aggregation/v2vnet.h)",
              &f.sender_geometry),
      Setting("cache_examples", "--cache-examples",
              "v2vnet/joint/delay: multi-vehicle examples precomputed (z of the frozen backbone; joint: BEV occupancy, 320 KB a "
              "vehicle) and sampled by the steps",
              &f.cache_examples)
          .Range(1, 100000),
      Setting("backbone_lr_scale", "--backbone-lr-scale", "joint: the backbone's learning rate relative to --lr", &f.backbone_lr_scale)
          .Range(1e-9, 1e9),
      Setting("box_beta", "--box-beta",
              "pretrain/v2vnet/joint/delay/lidar: smooth-l1 threshold of the box loss, in the targets' units (centre offsets in "
              "cells); below 1 it keeps pulling at sub-cell errors",
              &f.box_beta)
          .Range(0.01, 10),
      Setting("iou_aware_score", "--iou-aware-score",
              "v2vnet/joint/delay: the score's target at a positive cell is the IoU of the box it predicts (quality focal loss), "
              "so boxes that miss IoU 0.7 rank lower",
              &f.iou_aware_score),
      Setting("weight_ema", "--weight-ema",
              "v2vnet/joint/delay: ship a moving average of the trained weights with this decay per step, e.g. 0.995 (0: the last "
              "weights); model_last.pt keeps the last ones, the checkpoint both",
              &f.weight_ema)
          .Range(0, 0.9999),
      Setting("draco_bits", "--draco-bits", "lidar: Draco position bits of the senders' sweeps (as v2v eval)", &f.draco_bits).Range(6, 20),
      Setting("sender_codec", "--sender-codec",
              "v2vnet/delay: a learned codec model.pt; a share of the cached senders' z goes through it (Encode, Decode, as a "
              "receiver gets it, with --codec-budget) so the aggregation learns to fuse coded messages",
              &f.sender_codec),
      Setting("sender_codec_share", "--sender-codec-share", "v2vnet/delay: share of the senders coded by --sender-codec (others raw z)",
              &f.sender_codec_share)
          .Range(0, 1),
      Setting("max_delay_s", "--max-delay", "delay: senders' sweeps start U(0, this) seconds before the receiver's", &f.max_delay_s)
          .Range(0, 0.5),
  };
}

}  // namespace v2v::aggregation
