// `v2v train` and `v2v eval` (torch lives behind perception/train/trainer.h).
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "aggregation/method.h"
#include "cli/commands.h"
#include "core/model_paths.h"
#include "cli/fusion_commands.h"
#include "cli/progress_bar.h"
#include "core/atomic_file.h"
#include "perception/pr_plot.h"
#include "perception/train/codec_trainer.h"
#include "perception/train/trainer.h"

namespace v2v::cli {

void AddPerceptionCommands(CLI::App& app, const GlobalOptions& g) {
  {
    auto* cmd = app.add_subcommand("train", "train on V2V-Sim: stage pretrain (single-vehicle P&P network), codec (learned feature codec, backbone frozen), v2vnet (aggregation + output network, backbone frozen), joint (backbone + aggregation + output network, from a v2vnet model) delay (delay compensation only) or lidar (LiDAR Fusion's detector: the single-vehicle network fine-tuned on merged multi-vehicle sweeps)");
    auto o = std::make_shared<perception::TrainOptions>();
    auto co = std::make_shared<perception::CodecTrainOptions>();
    auto stage = std::make_shared<std::string>("pretrain");
    auto budget_min = std::make_shared<double>(0.0);
    auto out = std::make_shared<std::string>();
    auto steps = std::make_shared<int>(0);
    auto batch = std::make_shared<int>(0);
    auto lr = std::make_shared<double>(0.0);
    auto seed = std::make_shared<uint64_t>(0);
    cmd->add_option("--stage", *stage, "training stage: pretrain | codec | v2vnet | joint | delay | lidar")->capture_default_str()->check(CLI::IsMember({"pretrain", "codec", "v2vnet", "joint", "delay", "lidar"}));
    cmd->add_option("--out", *out, "output directory (model.pt, checkpoint.pt, train_log.jsonl); default deploy/models/STAGE");
    cmd->add_option("--steps", *steps, "optimiser steps (default: pretrain 3000, codec 3000, v2vnet/joint/delay/lidar 1500)")->check(CLI::Range(1, 10000000));
    cmd->add_option("--batch", *batch, "samples per step (default: pretrain 4, codec 8, v2vnet/joint/delay 4)")->check(CLI::Range(1, 64));
    cmd->add_option("--lr", *lr, "initial learning rate, cosine decay (default: pretrain 2e-3, codec 1e-3, v2vnet/joint/delay 1e-3)")->check(CLI::PositiveNumber);
    cmd->add_option("--seed", *seed, "data and initialisation seed (default: pretrain 1, codec 2, v2vnet/joint/delay 11)");
    cmd->add_option("--threads", o->threads, "torch threads")->capture_default_str()->check(CLI::Range(1, 64));
    cmd->add_option("--checkpoint-every", o->checkpoint_every, "steps between checkpoints")->capture_default_str()->check(CLI::PositiveNumber);
    cmd->add_option("--time-budget-min", *budget_min, "stop (checkpointed) after this many minutes; --resume continues")->check(CLI::NonNegativeNumber);
    cmd->add_flag("--resume", o->resume, "continue from OUT/checkpoint.pt");
    auto stop_after = std::make_shared<int>(0);
    cmd->add_option("--stop-after-steps", *stop_after,
                    "stop (checkpointed) after this many steps of this run, e.g. to reproduce a run a time budget ended")
        ->check(CLI::PositiveNumber);
    co->backbone_weights = "deploy/models/pretrain/model.pt";
    cmd->add_option("--lambda", co->lambda, "codec: distortion weight (rate + lambda * relative MSE)")->capture_default_str()->check(CLI::PositiveNumber);
    cmd->add_option("--task-weight", co->task_weight, "codec: weight of the frozen output network's loss on z_hat in the distortion (0: reconstruction only)")
        ->capture_default_str()->check(CLI::NonNegativeNumber);
    cmd->add_option("--object-weight", co->object_weight, "codec: reconstruction weight of cells on/next to objects vs others")
        ->capture_default_str()->check(CLI::PositiveNumber);
    cmd->add_option("--init", co->init, "pretrain: continue this single-vehicle model.pt (e.g. deploy/models/pretrain/model.pt with --box-beta); codec: start from this codec model.pt / checkpoint.pt (fine-tune another lambda); joint: the v2vnet model.pt (default deploy/models/v2vnet_long3); delay: the V2VNet model.pt to compensate (default deploy/models/box_beta3); v2vnet: optional warm start from a V2VNet model.pt (one with its own backbone, from the joint stage, keeps it frozen)");
    cmd->add_option("--backbone", co->backbone_weights, "codec, v2vnet, delay: frozen pretrained network (model.pt; codec: a joint model's backbone.pt for a codec matched to it); joint: the backbone's starting point; lidar: the network it fine-tunes")->capture_default_str();
    auto fo = AddFusionTrainOptions(cmd);
    cmd->callback([&g, o, co, fo, stage, budget_min, out, steps, batch, lr, seed, stop_after] {
      const sim::SimConfig config = LoadSimConfigOrThrow(g);
      const std::string dir = out->empty() ? "deploy/models/" + *stage : *out;
      if (*stage == "v2vnet" || *stage == "joint" || *stage == "delay" || *stage == "lidar") {
        aggregation::FusionTrainOptions f = *fo;
        f.stage = *stage;
        f.out_dir = dir;
        f.backbone_weights = co->backbone_weights;
        f.init = co->init;
        if (f.init.empty() && *stage == "joint") f.init = "deploy/models/v2vnet_long3/model.pt";  // the shipped chain
        if (f.init.empty() && *stage == "delay") f.init = "deploy/models/box_beta3/model.pt";
        if (*steps) f.steps = *steps;
        if (*batch) f.batch = *batch;
        if (*lr > 0) f.lr = *lr;
        if (*seed) f.seed = *seed;
        f.threads = o->threads;
        f.checkpoint_every = std::min(o->checkpoint_every, 50);
        f.resume = o->resume;
        f.time_budget_s = *budget_min * 60.0;
        f.max_steps_this_run = *stop_after;
        RunFusionTrain(config, LoadGridOrThrow(g), f);
        return;
      }
      if (*stage == "codec") {
        co->out_dir = dir;
        if (*steps) co->steps = *steps;
        if (*batch) co->batch = *batch;
        if (*lr > 0) co->lr = *lr;
        if (*seed) co->seed = *seed;
        co->threads = o->threads;
        co->checkpoint_every = o->checkpoint_every;
        co->resume = o->resume;
        co->time_budget_s = *budget_min * 60.0;
        co->max_steps_this_run = *stop_after;
        if (!std::filesystem::exists(ResolveModelPath(co->backbone_weights))) throw CommandError("backbone weights not found: " + co->backbone_weights);
        ProgressBar bar("train codec", co->steps);
        auto r = perception::TrainCodec(config, LoadGridOrThrow(g), *co, [&](const perception::CodecTrainProgress& p) {
          if (p.step % 5 == 0 || p.step == p.total) {
            bar.Update(p.step);
            if (p.step % 100 == 0)
              std::fprintf(stderr, "step %d loss %.4f (%.0f bytes/message, relative MSE %.4f, task %.4f) %.1f samples/s\n", p.step,
                           p.loss, p.bytes_per_message, p.rel_mse, p.task, p.samples_per_s);
          }
        });
        bar.Finish();
        Check(r.status());
        std::printf("%s after %d steps (%.0f s): %.0f bytes/message (estimated), relative MSE %.4f; model: %s/model.pt\n",
                    r->finished ? "finished" : "stopped by the time budget", r->steps_done, r->seconds, r->bytes_per_message,
                    r->rel_mse, dir.c_str());
        return;
      }
      o->out_dir = dir;
      o->init = co->init;          // pretrain: continue a single-vehicle model.pt
      o->box_beta = fo->box_beta;
      if (!o->init.empty() && !std::filesystem::exists(ResolveModelPath(o->init))) throw CommandError("--init not found: " + o->init);
      if (*steps) o->steps = *steps;
      if (*batch) o->batch = *batch;
      if (*lr > 0) o->lr = *lr;
      if (*seed) o->seed = *seed;
      o->time_budget_s = *budget_min * 60.0;
      o->max_steps_this_run = *stop_after;
      ProgressBar bar("train", o->steps);
      auto r = perception::TrainPretrain(config, LoadGridOrThrow(g), *o, [&](const perception::TrainProgress& p) {
        if (p.step % 5 == 0 || p.step == p.total) {
          bar.Update(p.step);
          if (p.step % 100 == 0)
            std::fprintf(stderr, "step %d loss %.4f (cls %.4f box %.4f forecast %.4f) %.1f samples/s\n", p.step, p.loss,
                         p.cls, p.box, p.forecast, p.samples_per_s);
        }
      });
      bar.Finish();
      Check(r.status());
      std::printf("%s after %d steps (%.0f s), loss %.4f; weights: %s/model.pt\n",
                  r->finished ? "finished" : "stopped by the time budget", r->steps_done, r->seconds, r->final_loss,
                  dir.c_str());
    });
  }
  {
    auto* cmd = app.add_subcommand("eval", "evaluate a method on a V2V-Sim split: AP, l2, TCR (JSON + table + PR plot)");
    auto o = std::make_shared<perception::EvalOptions>();
    auto method = std::make_shared<std::string>("nofusion");
    auto split = std::make_shared<std::string>("test");
    auto out = std::make_shared<std::string>();
    auto plot = std::make_shared<std::string>();
    o->weights = aggregation::MethodOptions().backbone_weights;  // the single-vehicle network No / Output Fusion run
    cmd->add_option("--method", *method,
                    aggregation::MethodNameList() + ", a comma-separated list of them, or all (the Table 1 methods on the same frames)")
        ->capture_default_str();
    cmd->add_option("--split", *split, "train, val, test (development) or test2 (held out: score once per frozen recipe)")->capture_default_str()->check(CLI::IsMember({"train", "val", "test", "test2"}));
    cmd->add_option("--weights", o->weights, "model.pt")->capture_default_str();
    cmd->add_option("--snippets", o->snippets, "snippets to evaluate")->capture_default_str()->check(CLI::PositiveNumber);
    cmd->add_option("--frame-stride", o->frame_stride, "frames between evaluated samples")->capture_default_str()->check(CLI::PositiveNumber);
    cmd->add_option("--threads", o->threads, "threads")->capture_default_str()->check(CLI::Range(1, 64));
    cmd->add_option("--out", *out, "write metrics JSON here");
    cmd->add_option("--plot", *plot, "write PR curves (PNG) here");
    cmd->add_option("--codec", o->codec, "send z through a feature codec first: none, raw, quantzstd, learned")
        ->capture_default_str()->check(CLI::IsMember({"none", "raw", "quantzstd", "learned"}));
    cmd->add_option("--codec-weights", o->codec_weights,
                    "learned codec model.pt (default: deploy/models/codec for No Fusion with --codec learned, whose z is the "
                    "pretrained backbone's; deploy/models/codec_joint for V2VNet + codec, matched to the shipped V2VNet's backbone)");
    auto fe = AddFusionEvalOptions(cmd);
    cmd->add_option("--dump-scoring", fe->dump_dir,
                    "write the scored frames here: gt.json and METHOD_det.json in v2v score's format (docs/metrics.md)");
    cmd->callback([&g, o, fe, method, split, out, plot] {
      const sim::SimConfig config = LoadSimConfigOrThrow(g);
      auto s = sim::ParseSplit(*split);
      Check(s.status());
      o->split = *s;
      if (*method != "nofusion" || !fe->study.empty()) {
        fe->options.split = *s;
        fe->options.snippets = o->snippets;
        fe->options.frame_stride = o->frame_stride;
        fe->options.threads = o->threads;
        if (!o->codec_weights.empty()) fe->options.codec_weights = o->codec_weights;
        fe->grid = LoadGridOrThrow(g);
        RunFusionEval(config, *fe, *method, *out, *plot);
        return;
      }
      if (!std::filesystem::exists(ResolveModelPath(o->weights))) throw CommandError("weights not found: " + o->weights);
      if (o->codec_weights.empty()) o->codec_weights = "deploy/models/codec/model.pt";
      ProgressBar bar("eval", o->snippets * ((config.NumFrames() - config.dataset.first_frame + o->frame_stride - 1) / o->frame_stride));
      auto r = perception::EvaluateNoFusion(config, LoadGridOrThrow(g), *o, [&](int d, int) { bar.Update(d); });
      bar.Finish();
      Check(r.status());
      std::printf("No Fusion on %s (%d frames), all objects in the region:\n%s", split->c_str(), r->frames,
                  perception::MetricsTable(r->all).c_str());
      std::printf("objects with > 20 LiDAR points: AP@0.5 %.1f, AP@0.7 %.1f\n", 100 * r->seen_20.ap50.ap, 100 * r->seen_20.ap70.ap);
      std::printf("per frame: voxelise %.2f ms, backbone %.2f ms, output network %.2f ms, decode %.2f ms (%d threads)\n",
                  r->ms_voxelize, r->ms_backbone, r->ms_head, r->ms_decode, o->threads);
      if (o->codec != "none")
        std::printf("codec %s: %.0f bytes per message (ratio %.0fx vs float32 z), encode %.2f ms, decode %.2f ms\n",
                    o->codec.c_str(), r->bytes_per_message, 64.0 * 100 * 40 * 4 / std::max(1.0, r->bytes_per_message),
                    r->ms_codec_encode, r->ms_codec_decode);
      if (!out->empty()) {
        nlohmann::json j = nlohmann::json::parse(perception::MetricsToJson(r->all));
        j["method"] = "nofusion";
        j["split"] = *split;
        j["frames"] = r->frames;
        j["weights"] = o->weights;
        j["seen_20"] = {{"ap50", 100 * r->seen_20.ap50.ap}, {"ap70", 100 * r->seen_20.ap70.ap}};
        j["ms_per_frame"] = {{"voxelize", r->ms_voxelize}, {"backbone", r->ms_backbone}, {"head", r->ms_head},
                             {"decode", r->ms_decode}, {"threads", o->threads}};
        if (o->codec != "none")
          j["codec"] = {{"name", o->codec}, {"weights", o->codec == "learned" ? o->codec_weights : ""},
                        {"bytes_per_message", r->bytes_per_message}, {"ms_encode", r->ms_codec_encode},
                        {"ms_decode", r->ms_codec_decode}};
        Check(WriteFileAtomically(*out, j.dump(1) + "\n"));
      }
      if (!plot->empty())
        Check(perception::WritePrCurvePng({{"IoU 0.5", &r->all.ap50}, {"IoU 0.7", &r->all.ap70}}, *plot));
      if (!fe->dump_dir.empty()) DumpScoringFiles(fe->dump_dir, {{"nofusion", &r->frames_all}});
    });
  }
}

}  // namespace v2v::cli
