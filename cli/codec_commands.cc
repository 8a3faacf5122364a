// `v2v inspect FILE` (a bitstream's header and stats) and `v2v bench codec` (message sizes,
// ratios, coding times, entropy-coder overhead, Draco on real sweeps: compression/codec_bench.h,
// on the test split's z and sweeps). Torch stays behind compression/learned/learned_codec.h and
// perception/train/feature_maps.h.
#include <cstdio>
#include <fstream>
#include <iterator>
#include <memory>

#include "aggregation/train/fusion_eval.h"
#include "cli/bench_output.h"
#include "cli/commands.h"
#include "cli/progress_bar.h"
#include "compression/codec_bench.h"
#include "compression/learned/bitstream_inspect.h"
#include "perception/rate_plot_inputs.h"
#include "perception/train/codec_bench_run.h"

namespace v2v::cli {
namespace {

void RunInspect(const std::string& path, const std::string& codec_weights) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw CommandError("cannot open " + path);
  auto r = compression::InspectBitstream({std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()}, codec_weights);
  if (!r.ok()) throw CommandError(path + ": " + r.status().message());
  std::printf("%s", r->text.c_str());
  Check(r->decode);
}

void RunPlotRate(const std::vector<std::string>& inputs, const std::string& metric, const std::string& out) {
  auto c = perception::RateCurvesOfEvalFiles(inputs, metric);
  Check(c.status());
  Check(perception::WriteRateAccuracyPng(c->series, c->references, metric == "ap70" ? "AP@0.7 (%)" : "AP@0.5 (%)", out));
  std::printf("wrote %s\n", out.c_str());
}

// What a coded message costs in accuracy (issue 28's measure): the shipped V2VNet on raw z
// and through its codec at the bench's budget, the same frames, the paired difference.
nlohmann::json CodecAccuracy(const vehicle::ExperimentConfig& c, const perception::CodecBenchRunOptions& o, std::string* line) {
  auto split = sim::ParseSplit(o.accuracy_split);
  Check(split.status());
  aggregation::FusionEvalOptions eo;
  eo.methods = {"v2vnet", "v2vnet+codec"};
  eo.split = *split;
  eo.snippets = o.accuracy_snippets;
  eo.codec_budget_bytes = o.codec_budget_bytes;
  ProgressBar bar(std::string("accuracy (") + sim::SplitName(*split) + ")");
  auto r = aggregation::EvaluateFusion(c.sim, c.grid, eo, [&](int done, int total) { bar.Update(done, total); });
  bar.Finish();
  Check(r.status());
  nlohmann::json a = {{"split", sim::SplitName(*split)},          {"frames", r->frames},
                      {"codec_weights", eo.codec_weights},        {"fusion_weights", eo.fusion_weights},
                      {"codec_budget_bytes", eo.codec_budget_bytes}, {"v2vnet_graph", r->v2vnet_graph}};
  for (const aggregation::MethodEval& m : r->methods) {
    const std::string key = m.method == "v2vnet" ? "raw_z" : "coded";
    a[key] = {{"ap50", 100 * m.all.ap50.ap}, {"ap70", 100 * m.all.ap70.ap}, {"l2_3s", m.all.forecast.l2_3s}};
    if (key == "coded") {
      a[key]["bytes_per_message"] = m.bytes_per_message;
      a[key]["bytes_p99"] = m.bytes_p99;
    }
  }
  char buf[160];
  *line = std::string("accuracy, ") + sim::SplitName(*split) + " (" + std::to_string(r->frames) +
          " frames), V2VNet through its codec - on raw z:";
  for (const perception::PairedDifference& d : r->paired_differences) {
    if (d.method != "v2vnet+codec" || d.baseline != "v2vnet") continue;
    a["loss"][d.metric] = {{"observed", d.observed}, {"mean", d.mean}, {"ci95", {d.ci95_lo, d.ci95_hi}}};
    std::snprintf(buf, sizeof buf, " %s %+.2f [%+.2f, %+.2f]", d.metric.c_str(), d.observed, d.ci95_lo, d.ci95_hi);
    *line += buf;
  }
  *line += "\n";
  return a;
}

}  // namespace

void AddCodecCommands(CLI::App& app, CLI::App* bench, const GlobalOptions& g) {
  {
    auto* cmd = app.add_subcommand("inspect", "print a coded message's container header, sections and rate");
    auto path = std::make_shared<std::string>();
    auto weights = std::make_shared<std::string>();
    cmd->add_option("file", *path, "bitstream file (V2VB container)")->required()->check(CLI::ExistingFile);
    cmd->add_option("--codec-weights", *weights, "learned codec model.pt: also decode and summarise the features");
    cmd->callback([path, weights] { RunInspect(*path, *weights); });
  }
  {
    auto* plot = app.add_subcommand("plot", "pictures from result files");
    plot->require_subcommand(1);
    auto* cmd = plot->add_subcommand("rate", "rate-accuracy curve (PNG) from `v2v eval --codec ... --out` JSON files");
    auto inputs = std::make_shared<std::vector<std::string>>();
    auto metric = std::make_shared<std::string>("ap70");
    auto out = std::make_shared<std::string>("rate_accuracy.png");
    cmd->add_option("inputs", *inputs, "SERIES[:LABEL]=EVAL_JSON ... (files without a codec are reference lines)")->required();
    cmd->add_option("--metric", *metric, "ap50 or ap70")->capture_default_str()->check(CLI::IsMember({"ap50", "ap70"}));
    cmd->add_option("--out", *out, "PNG output")->capture_default_str();
    cmd->callback([inputs, metric, out] { RunPlotRate(*inputs, *metric, *out); });
  }
  AddBenchSubcommand(bench, "codec", "feature codecs on real z, rANS throughput and overhead, Draco on real sweeps",
                     &perception::CodecBenchRunSettings, "docs/bench/codec.json", [&g](perception::CodecBenchRunOptions o, const std::string& out) {
                       StagedProgress bar;
                       o.progress = [&](const std::string& stage, int done, int total) { bar.Update(stage, done, total); };
                       const vehicle::ExperimentConfig c = LoadConfigOrThrow(g);
                       if (!o.accuracy_split.empty()) Check(sim::ParseSplit(o.accuracy_split).status());  // before any work
                       auto j = perception::RunCodecBench(c.sim, c.grid, o);
                       bar.Finish();
                       Check(j.status());
                       std::string accuracy;
                       if (!o.accuracy_split.empty()) (*j)["accuracy"] = CodecAccuracy(c, o, &accuracy);
                       EmitBenchReport(*j, compression::CodecSuiteTable(*j) + accuracy, out);
                     });
}

}  // namespace v2v::cli
