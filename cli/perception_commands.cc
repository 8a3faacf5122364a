// `v2v train` and `v2v eval` (torch lives behind perception/train/trainer.h).
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "cli/progress_bar.h"
#include "core/atomic_file.h"
#include "perception/pr_plot.h"
#include "perception/train/trainer.h"

namespace v2v::cli {

void AddPerceptionCommands(CLI::App& app, const GlobalOptions& g) {
  {
    auto* cmd = app.add_subcommand("train", "train the perception network on V2V-Sim (stage pretrain: single vehicle)");
    auto o = std::make_shared<perception::TrainOptions>();
    auto stage = std::make_shared<std::string>("pretrain");
    auto budget_min = std::make_shared<double>(0.0);
    o->out_dir = "deploy/models/pretrain";
    cmd->add_option("--stage", *stage, "training stage")->capture_default_str()->check(CLI::IsMember({"pretrain"}));
    cmd->add_option("--out", o->out_dir, "output directory (model.pt, checkpoint.pt, train_log.jsonl)")->capture_default_str();
    cmd->add_option("--steps", o->steps, "optimiser steps")->capture_default_str()->check(CLI::Range(1, 10000000));
    cmd->add_option("--batch", o->batch, "samples per step")->capture_default_str()->check(CLI::Range(1, 64));
    cmd->add_option("--lr", o->lr, "initial learning rate (cosine decay)")->capture_default_str()->check(CLI::PositiveNumber);
    cmd->add_option("--seed", o->seed, "data and initialisation seed")->capture_default_str();
    cmd->add_option("--threads", o->threads, "torch threads")->capture_default_str()->check(CLI::Range(1, 64));
    cmd->add_option("--checkpoint-every", o->checkpoint_every, "steps between checkpoints")->capture_default_str()->check(CLI::PositiveNumber);
    cmd->add_option("--time-budget-min", *budget_min, "stop (checkpointed) after this many minutes; --resume continues")->check(CLI::NonNegativeNumber);
    cmd->add_flag("--resume", o->resume, "continue from OUT/checkpoint.pt");
    cmd->callback([&g, o, budget_min] {
      const sim::SimConfig config = LoadSimConfigOrThrow(g);
      o->time_budget_s = *budget_min * 60.0;
      ProgressBar bar("train", o->steps);
      auto r = perception::TrainPretrain(config, perception::BevGrid(), *o, [&](const perception::TrainProgress& p) {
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
                  o->out_dir.c_str());
    });
  }
  {
    auto* cmd = app.add_subcommand("eval", "evaluate a method on a V2V-Sim split: AP, l2, TCR (JSON + table + PR plot)");
    auto o = std::make_shared<perception::EvalOptions>();
    auto method = std::make_shared<std::string>("nofusion");
    auto split = std::make_shared<std::string>("test");
    auto out = std::make_shared<std::string>();
    auto plot = std::make_shared<std::string>();
    o->weights = "deploy/models/pretrain/model.pt";
    cmd->add_option("--method", *method, "nofusion (fusion methods arrive with the aggregation issue)")
        ->capture_default_str()->check(CLI::IsMember({"nofusion"}));
    cmd->add_option("--split", *split, "train, val or test")->capture_default_str()->check(CLI::IsMember({"train", "val", "test"}));
    cmd->add_option("--weights", o->weights, "model.pt")->capture_default_str();
    cmd->add_option("--snippets", o->snippets, "snippets to evaluate")->capture_default_str()->check(CLI::PositiveNumber);
    cmd->add_option("--frame-stride", o->frame_stride, "frames between evaluated samples")->capture_default_str()->check(CLI::PositiveNumber);
    cmd->add_option("--threads", o->threads, "threads")->capture_default_str()->check(CLI::Range(1, 64));
    cmd->add_option("--out", *out, "write metrics JSON here");
    cmd->add_option("--plot", *plot, "write PR curves (PNG) here");
    cmd->callback([&g, o, split, out, plot] {
      const sim::SimConfig config = LoadSimConfigOrThrow(g);
      auto s = sim::ParseSplit(*split);
      Check(s.status());
      o->split = *s;
      if (!std::filesystem::exists(o->weights)) throw CommandError("weights not found: " + o->weights);
      ProgressBar bar("eval", o->snippets * ((config.NumFrames() - config.dataset.first_frame + o->frame_stride - 1) / o->frame_stride));
      auto r = perception::EvaluateNoFusion(config, perception::BevGrid(), *o, [&](int d, int) { bar.Update(d); });
      bar.Finish();
      Check(r.status());
      std::printf("No Fusion on %s (%d frames), all objects in the region:\n%s", split->c_str(), r->frames,
                  perception::MetricsTable(r->all).c_str());
      std::printf("objects with > 20 LiDAR points: AP@0.5 %.1f, AP@0.7 %.1f\n", 100 * r->seen_20.ap50.ap, 100 * r->seen_20.ap70.ap);
      std::printf("per frame: voxelise %.2f ms, backbone %.2f ms, output network %.2f ms, decode %.2f ms (%d threads)\n",
                  r->ms_voxelize, r->ms_backbone, r->ms_head, r->ms_decode, o->threads);
      if (!out->empty()) {
        nlohmann::json j = nlohmann::json::parse(perception::MetricsToJson(r->all));
        j["method"] = "nofusion";
        j["split"] = *split;
        j["frames"] = r->frames;
        j["weights"] = o->weights;
        j["seen_20"] = {{"ap50", 100 * r->seen_20.ap50.ap}, {"ap70", 100 * r->seen_20.ap70.ap}};
        j["ms_per_frame"] = {{"voxelize", r->ms_voxelize}, {"backbone", r->ms_backbone}, {"head", r->ms_head},
                             {"decode", r->ms_decode}, {"threads", o->threads}};
        Check(WriteFileAtomically(*out, j.dump(1) + "\n"));
      }
      if (!plot->empty())
        Check(perception::WritePrCurvePng({{"IoU 0.5", &r->all.ap50}, {"IoU 0.7", &r->all.ap70}}, *plot));
    });
  }
}

}  // namespace v2v::cli
