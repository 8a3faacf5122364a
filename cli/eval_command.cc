// `v2v eval`: a method (or the Table 1 methods, or one of the paper's studies) on a V2V-Sim
// split — No Fusion through perception/train/trainer.h (with its feature codecs), the fusion
// methods through aggregation/train/fusion_eval.h, the studies through fusion_study.h.
#include <cstdio>
#include <memory>

#include "aggregation/method_settings.h"
#include "aggregation/train/eval_settings.h"
#include "aggregation/train/fusion_study.h"
#include "cli/commands.h"
#include "cli/progress_bar.h"
#include "cli/setting_options.h"
#include "core/atomic_file.h"
#include "perception/pr_plot.h"
#include "perception/train/nofusion_report.h"

namespace v2v::cli {
namespace {

struct EvalArgs {
  perception::EvalOptions nofusion;       // --method nofusion; its split is every method's
  aggregation::FusionEvalOptions fusion;  // the fusion methods and studies; its frames and threads are every method's
  std::string method = "nofusion";
  std::string study;  // empty: one evaluation of `method`
  std::string study_dir = "docs/studies";
  aggregation::EvalOutputs out;
};

void RunNoFusion(const GlobalOptions& g, EvalArgs& a) {
  perception::EvalOptions& o = a.nofusion;
  if (a.fusion.precision != "fp32")
    throw CommandError("--precision applies to the vehicle pipeline's evaluation: name another method too (e.g. --method "
                       "nofusion,output), which scores No Fusion through it");
  o.snippets = a.fusion.snippets, o.frame_stride = a.fusion.frame_stride, o.threads = a.fusion.threads;
  NeedWeights(o.weights);
  if (o.codec_weights.empty()) o.codec_weights = "deploy/models/codec/model.pt";  // the pretrained backbone's codec
  const vehicle::ExperimentConfig c = LoadConfigOrThrow(g);
  const auto r = WithProgress("eval", [&](auto p) { return perception::EvaluateNoFusion(c.sim, c.grid, o, p); });
  std::printf("%s", perception::NoFusionEvalSummary(r, o).c_str());
  if (!a.out.json.empty()) Check(WriteFileAtomically(a.out.json, perception::NoFusionEvalJson(r, o) + "\n"));
  if (!a.out.plot.empty()) Check(perception::WritePrCurvePng({{"IoU 0.5", &r.all.ap50}, {"IoU 0.7", &r.all.ap70}}, a.out.plot));
  if (!a.out.dump_dir.empty()) Check(perception::WriteScoringDump(a.out.dump_dir, {{"nofusion", &r.frames_all}}));
  if (!a.out.dump_dir.empty()) std::printf("wrote %s/gt.json and nofusion_det.json (score with v2v score --gt --det)\n", a.out.dump_dir.c_str());
}

void RunFusion(const GlobalOptions& g, EvalArgs& a) {
  aggregation::FusionEvalOptions& o = a.fusion;
  o.split = a.nofusion.split;
  if (!a.nofusion.codec_weights.empty()) o.codec_weights = a.nofusion.codec_weights;
  NeedWeights(o.backbone_weights);
  if (a.study.empty()) {
    auto methods = aggregation::ParseMethodList(a.method);
    Check(methods.status());
    o.methods = *methods;
  }
  const vehicle::ExperimentConfig c = LoadConfigOrThrow(g);
  auto text = aggregation::EvaluateOrStudy(
      a.study, o, a.out, a.study_dir,
      [&](const aggregation::FusionEvalOptions& run, const std::string& label) {
        ProgressBar bar(label);
        auto r = aggregation::EvaluateFusion(c.sim, c.grid, run, [&](int done, int total) { bar.Update(done, total); });
        bar.Finish();
        return r;
      },
      [](const std::string& t) { std::printf("%s", t.c_str()); });
  Check(text.status());
  std::printf("%s", text->c_str());
}

}  // namespace

void AddEvalCommand(CLI::App& app, const GlobalOptions& g) {
  auto* cmd = app.add_subcommand("eval", "evaluate a method on a V2V-Sim split: AP, l2, TCR (JSON + table + PR plot)");
  auto a = std::make_shared<EvalArgs>();
  a->nofusion.weights = aggregation::MethodOptions().backbone_weights;  // the single-vehicle network No / Output Fusion run
  cmd->add_option("--method", a->method, aggregation::MethodNameList() + ", a comma-separated list of them, or all (the Table 1 "
                                         "methods on the same frames)")->capture_default_str();
  AddSplitOption(cmd, a->nofusion.split);
  cmd->add_option("--weights", a->nofusion.weights, "No Fusion: model.pt")->capture_default_str();
  a->fusion.snippets = a->nofusion.snippets;  // every method's frames: No Fusion's defaults
  AddSettingOptions(cmd, OnlySettings(aggregation::FusionEvalSettings(a->fusion), {"snippets", "frame_stride", "threads", "calibrate_int8"}));
  cmd->add_option("--out", a->out.json, "write metrics JSON here");
  cmd->add_option("--plot", a->out.plot, "write PR curves (PNG) here");
  cmd->add_option("--dump-scoring", a->out.dump_dir, "write the scored frames here: gt.json and METHOD_det.json in v2v score's format "
                                                     "(docs/metrics.md)");
  cmd->add_option("--codec", a->nofusion.codec, "No Fusion: send z through a feature codec first: none, raw, quantzstd, learned")
      ->capture_default_str()->check(CLI::IsMember({"none", "raw", "quantzstd", "learned"}));
  cmd->add_option("--codec-weights", a->nofusion.codec_weights,
                  "learned codec model.pt (default: deploy/models/codec for No Fusion with --codec learned, whose z is the "
                  "pretrained backbone's; deploy/models/codec_joint for V2VNet + codec, matched to the shipped V2VNet's backbone)");
  cmd->add_option("--study", a->study, "run a study of the paper: table1, delay, pose-noise, density, compression, visibility, mixed")
      ->check(CLI::IsMember(std::vector<std::string>(aggregation::kStudies.begin(), aggregation::kStudies.end())));
  cmd->add_option("--study-dir", a->study_dir, "studies write STUDY.json, STUDY.md and STUDY.png here")->capture_default_str();
  AddSettingOptions(cmd, WithoutSettings(aggregation::MethodSettings(a->fusion), {"codec_weights", "z_channels"}));
  AddSettingOptions(cmd, aggregation::FusionScenarioSettings(a->fusion));
  cmd->callback([&g, a] {
    // No Fusion alone has its own, faster evaluator; calibrating its output network needs the
    // vehicle pipeline's (which observes the heads), so --calibrate-int8 takes that one.
    const bool calibrate = !a->fusion.calibrate_int8.empty();
    if (calibrate && a->nofusion.weights != aggregation::MethodOptions().backbone_weights)
      throw CommandError("--calibrate-int8 runs the vehicle pipeline's evaluation, whose single-vehicle network is --backbone, not --weights");
    a->method == "nofusion" && a->study.empty() && !calibrate ? RunNoFusion(g, *a) : RunFusion(g, *a);
  });
}

}  // namespace v2v::cli
