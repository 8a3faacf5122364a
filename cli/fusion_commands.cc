#include "cli/fusion_commands.h"

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "aggregation/train/fusion_bench.h"
#include "aggregation/train/eval_settings.h"
#include "aggregation/train/fusion_study.h"
#include "cli/bench_output.h"
#include "cli/fleet_run.h"
#include "cli/progress_bar.h"
#include "aggregation/method_settings.h"
#include "cli/setting_options.h"
#include "core/atomic_file.h"
#include "core/model_paths.h"
#include "perception/pr_plot.h"

namespace v2v::cli {
namespace {

namespace fs = std::filesystem;
using aggregation::FusionEvalOptions;
using aggregation::FusionEvalResult;

std::vector<std::string> SplitList(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

FusionEvalResult RunOne(const sim::SimConfig& c, const perception::BevGrid& grid, const FusionEvalOptions& o, const std::string& label) {
  for (const std::string& w : {o.backbone_weights})
    if (!fs::exists(ResolveModelPath(w))) throw CommandError("weights not found: " + w);
  return WithProgress(label, [&](auto progress) { return aggregation::EvaluateFusion(c, grid, o, progress); });
}

}  // namespace

std::shared_ptr<FusionEvalCli> AddFusionEvalOptions(CLI::App* cmd) {
  auto f = std::make_shared<FusionEvalCli>();
  auto& o = f->options;
  cmd->add_option("--study", f->study, "run a study of the paper: table1, delay, pose-noise, density, compression, visibility, mixed")
      ->check(CLI::IsMember({"table1", "delay", "pose-noise", "density", "compression", "visibility", "mixed"}));
  cmd->add_option("--study-dir", f->out_dir, "studies write STUDY.json, STUDY.md and STUDY.png here")->capture_default_str();
  AddSettingOptions(cmd, WithoutSettings(aggregation::MethodSettings(o), {"codec_weights", "z_channels"}));
  AddSettingOptions(cmd, aggregation::FusionScenarioSettings(o));
  return f;
}

void DumpScoringFiles(const std::string& dir, const std::vector<std::pair<std::string, const std::vector<perception::EvalFrame>*>>& methods) {
  Check(perception::WriteScoringDump(dir, methods));
  std::string names;
  for (const auto& m : methods) names += (names.empty() ? "" : ", ") + m.first + "_det.json";
  std::printf("wrote %s/gt.json and %s (score with v2v score --gt --det)\n", dir.c_str(), names.c_str());
}

void DumpMethods(const std::string& dir, const FusionEvalResult& r) {
  std::vector<std::pair<std::string, const std::vector<perception::EvalFrame>*>> dumped;
  for (const auto& me : r.methods) dumped.push_back({me.method, &me.frames});
  DumpScoringFiles(dir, dumped);
}

// One evaluation's console report and its --out JSON, --plot PR curves and --dump-scoring files.
void ReportOne(const FusionEvalResult& r, const FusionEvalOptions& o, const std::string& out_json, const std::string& plot,
               const std::string& dump_dir) {
  std::printf("%d frames, %.2f senders per receiver on average:\n%s\nAP@0.5 by LiDAR points on the object (receiver's own sweep) and by speed (objects):\n%s",
              r.frames, r.mean_senders, aggregation::FusionEvalTable(r).c_str(), aggregation::VisibilityTable(r).c_str());
  if (!r.paired_differences.empty())
    std::printf("\nPaired differences over frames, observed [95 %% bootstrap interval, %d resamples]:\n%s", o.bootstrap_resamples,
                aggregation::PairedDifferencesTable(r).c_str());
  for (const auto& me : r.methods) std::printf("%s: %.1f ms per frame at the receiver (%d threads)\n", me.method.c_str(), me.ms_receiver, o.threads);
  if (!out_json.empty()) Check(WriteFileAtomically(out_json, aggregation::FusionEvalToJson(r, o) + "\n"));
  std::vector<std::pair<std::string, const perception::ApResult*>> curves;
  for (const auto& me : r.methods) curves.push_back({me.method + " IoU 0.7", &me.all.ap70});
  if (!plot.empty()) Check(perception::WritePrCurvePng(curves, plot));
  if (!dump_dir.empty()) DumpMethods(dump_dir, r);
}

void RunFusionEval(const sim::SimConfig& c, FusionEvalCli& f, const std::string& method, const std::string& out_json,
                   const std::string& plot) {
  if (!f.study.empty()) {
    auto plan = aggregation::PlanStudy(f.study, f.options);
    Check(plan.status());
    const bool single = plan->runs.size() == 1;
    if (!single && (!out_json.empty() || !plot.empty() || !f.dump_dir.empty()))
      throw CommandError("--out, --plot and --dump-scoring are for one evaluation; the " + f.study + " study writes " + f.out_dir + "/" +
                         f.study + ".{json,md,png}");
    auto md = aggregation::RunStudy(*plan, [&](const aggregation::StudyRun& run) -> StatusOr<FusionEvalResult> {
      FusionEvalResult r = RunOne(c, f.grid, run.options, run.label);
      if (single) ReportOne(r, run.options, out_json, plot, f.dump_dir);
      else std::printf("%s:\n%s", run.label.c_str(), aggregation::FusionEvalTable(r).c_str());
      return r;
    }, f.out_dir);
    Check(md.status());
    std::printf("%s\nwrote %s/%s.{json,md,png}\n", md->c_str(), f.out_dir.c_str(), f.study.c_str());
    return;
  }
  FusionEvalOptions o = f.options;
  o.methods = method == "all" ? std::vector<std::string>{"nofusion", "output", "lidar", "v2vnet", "v2vnet+codec"} : SplitList(method);
  ReportOne(RunOne(c, f.grid, o, "eval"), o, out_json, plot, f.dump_dir);
}

void AddFusionBench(CLI::App* bench, const GlobalOptions& g) {
  auto* cmd = bench->add_subcommand("fusion", "V2VNet at the receiver on one core: aggregation of 0..6 real feature maps + output network, vs No Fusion");
  auto o = std::make_shared<aggregation::FusionBenchOptions>();
  auto out = std::make_shared<std::string>("docs/bench/fusion.json");
  cmd->add_option("--backbone", o->backbone_weights, "single-vehicle model.pt")->capture_default_str();
  cmd->add_option("--fusion-weights", o->fusion_weights, "V2VNet model.pt")->capture_default_str();
  cmd->add_option("--threads", o->threads, "torch threads")->capture_default_str()->check(CLI::Range(1, 64));
  cmd->add_option("--reps", o->reps, "repetitions per measurement (median reported)")->capture_default_str()->check(CLI::Range(1, 1000));
  cmd->add_flag("--full-graph", o->full_graph, "also time the full graph (every node updated) with the same weights");
  cmd->add_option("--compare-weights", o->compare_weights,
                  "also time the aggregation with this V2VNet model.pt against --fusion-weights, alternating in the same process");
  cmd->add_option("--out", *out, "JSON report")->capture_default_str();
  cmd->callback([&g, o, out] {
    const sim::SimConfig c = LoadSimConfigOrThrow(g);
    for (const std::string& w : {o->backbone_weights, o->fusion_weights, o->compare_weights})
      if (!w.empty() && !fs::exists(ResolveModelPath(w))) throw CommandError("weights not found: " + w);
    auto r = aggregation::BenchFusion(c, LoadGridOrThrow(g), *o);
    Check(r.status());
    EmitBenchReport(aggregation::ReportFusionBench(*r, *o), *out);
  });
}

}  // namespace v2v::cli
