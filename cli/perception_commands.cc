// `v2v train` and `v2v eval` (torch lives behind perception/train/trainer.h).
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "aggregation/method.h"
#include "aggregation/train/train_stage.h"
#include "cli/commands.h"
#include "cli/fusion_commands.h"
#include "cli/progress_bar.h"
#include "core/atomic_file.h"
#include "core/model_paths.h"
#include "perception/pr_plot.h"
#include "perception/train/nofusion_report.h"

namespace v2v::cli {

void AddPerceptionCommands(CLI::App& app, const GlobalOptions& g) {
  {
    auto* cmd = app.add_subcommand("train", "train on V2V-Sim: stage pretrain (single-vehicle P&P network), codec (learned feature codec, backbone frozen), v2vnet (aggregation + output network, backbone frozen), joint (backbone + aggregation + output network, from a v2vnet model) delay (delay compensation only) or lidar (LiDAR Fusion's detector: the single-vehicle network fine-tuned on merged multi-vehicle sweeps)");
    auto r = std::make_shared<aggregation::TrainStageRequest>();
    auto budget_min = std::make_shared<double>(0.0);
    cmd->add_option("--stage", r->stage, "training stage: pretrain | codec | v2vnet | joint | delay | lidar")->capture_default_str()
        ->check(CLI::IsMember(std::vector<std::string>(aggregation::kTrainStages.begin(), aggregation::kTrainStages.end())));
    cmd->add_option("--out", r->out_dir, "output directory (model.pt, checkpoint.pt, train_log.jsonl); default deploy/models/STAGE");
    cmd->add_option("--steps", r->steps, "optimiser steps (default: pretrain 3000, codec 3000, v2vnet/joint/delay/lidar 1500)")->check(CLI::Range(1, 10000000));
    cmd->add_option("--batch", r->batch, "samples per step (default: pretrain 4, codec 8, v2vnet/joint/delay 4)")->check(CLI::Range(1, 64));
    cmd->add_option("--lr", r->lr, "initial learning rate, cosine decay (default: pretrain 2e-3, codec 1e-3, v2vnet/joint/delay 1e-3)")->check(CLI::PositiveNumber);
    cmd->add_option("--seed", r->seed, "data and initialisation seed (default: pretrain 1, codec 2, v2vnet/joint/delay 11)");
    cmd->add_option("--threads", r->threads, "torch threads")->capture_default_str()->check(CLI::Range(1, 64));
    cmd->add_option("--checkpoint-every", r->checkpoint_every, "steps between checkpoints")->capture_default_str()->check(CLI::PositiveNumber);
    cmd->add_option("--time-budget-min", *budget_min, "stop (checkpointed) after this many minutes; --resume continues")->check(CLI::NonNegativeNumber);
    cmd->add_flag("--resume", r->resume, "continue from OUT/checkpoint.pt");
    cmd->add_option("--stop-after-steps", r->stop_after_steps,
                    "stop (checkpointed) after this many steps of this run, e.g. to reproduce a run a time budget ended")
        ->check(CLI::PositiveNumber);
    auto& co = r->codec;
    cmd->add_option("--lambda", co.lambda, "codec: distortion weight (rate + lambda * relative MSE)")->capture_default_str()->check(CLI::PositiveNumber);
    cmd->add_option("--task-weight", co.task_weight, "codec: weight of the frozen output network's loss on z_hat in the distortion (0: reconstruction only)")
        ->capture_default_str()->check(CLI::NonNegativeNumber);
    cmd->add_option("--object-weight", co.object_weight, "codec: reconstruction weight of cells on/next to objects vs others")
        ->capture_default_str()->check(CLI::PositiveNumber);
    cmd->add_option("--init", r->init, "pretrain: continue this single-vehicle model.pt (e.g. deploy/models/pretrain/model.pt with --box-beta); codec: start from this codec model.pt / checkpoint.pt (fine-tune another lambda); joint: the v2vnet model.pt (default deploy/models/v2vnet_long3); delay: the V2VNet model.pt to compensate (default deploy/models/box_beta3); v2vnet: optional warm start from a V2VNet model.pt (one with its own backbone, from the joint stage, keeps it frozen)");
    cmd->add_option("--backbone", r->backbone, "codec, v2vnet, delay: frozen pretrained network (model.pt; codec: a joint model's backbone.pt for a codec matched to it); joint: the backbone's starting point; lidar: the network it fine-tunes")->capture_default_str();
    AddFusionTrainOptions(cmd, r->fusion);
    cmd->callback([&g, r, budget_min] {
      r->time_budget_s = *budget_min * 60.0;
      StagedProgress bar;
      auto summary = aggregation::RunTrainStage(LoadSimConfigOrThrow(g), LoadGridOrThrow(g), *r, [&](const aggregation::TrainStageProgress& p) {
        bar.Update(p.phase, p.done, p.total);
        if (!p.line.empty()) std::fprintf(stderr, "%s\n", p.line.c_str());
      });
      bar.Finish();
      Check(summary.status());
      std::printf("%s\n", summary->c_str());
    });
  }
  {
    auto* cmd = app.add_subcommand("eval", "evaluate a method on a V2V-Sim split: AP, l2, TCR (JSON + table + PR plot)");
    auto o = std::make_shared<perception::EvalOptions>();
    auto method = std::make_shared<std::string>("nofusion");
    auto out = std::make_shared<std::string>();
    auto plot = std::make_shared<std::string>();
    o->weights = aggregation::MethodOptions().backbone_weights;  // the single-vehicle network No / Output Fusion run
    cmd->add_option("--method", *method,
                    aggregation::MethodNameList() + ", a comma-separated list of them, or all (the Table 1 methods on the same frames)")
        ->capture_default_str();
    AddSplitOption(cmd, o->split);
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
    cmd->callback([&g, o, fe, method, out, plot] {
      const sim::SimConfig config = LoadSimConfigOrThrow(g);
      if (*method != "nofusion" || !fe->study.empty()) {
        fe->options.split = o->split;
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
      const auto r = WithProgress("eval", [&](auto progress) { return perception::EvaluateNoFusion(config, LoadGridOrThrow(g), *o, progress); });
      std::printf("%s", perception::NoFusionEvalSummary(r, *o).c_str());
      if (!out->empty()) Check(WriteFileAtomically(*out, perception::NoFusionEvalJson(r, *o) + "\n"));
      if (!plot->empty()) Check(perception::WritePrCurvePng({{"IoU 0.5", &r.all.ap50}, {"IoU 0.7", &r.all.ap70}}, *plot));
      if (!fe->dump_dir.empty()) DumpScoringFiles(fe->dump_dir, {{"nofusion", &r.frames_all}});
    });
  }
}

}  // namespace v2v::cli
