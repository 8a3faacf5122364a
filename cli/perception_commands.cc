// `v2v train` and `v2v eval` (torch lives behind perception/train/trainer.h).
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "aggregation/method.h"
#include "aggregation/train/train_settings.h"
#include "cli/commands.h"
#include "cli/fusion_commands.h"
#include "cli/progress_bar.h"
#include "cli/setting_options.h"
#include "core/atomic_file.h"
#include "core/model_paths.h"
#include "perception/pr_plot.h"
#include "perception/train/nofusion_report.h"

namespace v2v::cli {

void AddPerceptionCommands(CLI::App& app, const GlobalOptions& g) {
  {
    auto* cmd = app.add_subcommand("train", "train on V2V-Sim, one stage of the shipped chain (--stage); the run's settings go to "
                                            "OUT/train_request.json beside its weights");
    auto r = std::make_shared<aggregation::TrainStageRequest>();
    AddSettingOptions(cmd, aggregation::TrainStageSettings(*r));
    cmd->callback([&g, r] {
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
