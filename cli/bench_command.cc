// `v2v bench ...`: measured numbers for the README (speed is measured here, never asserted
// in tests). Writes JSON and prints a table.
#include <cstdio>
#include <memory>

#include "cli/bench_output.h"
#include "cli/commands.h"
#include "cli/fleet_run.h"
#include "cli/progress_bar.h"
#include "aggregation/method_settings.h"
#include "cli/setting_options.h"
#include "core/model_paths.h"
#include "aggregation/train/fusion_bench.h"
#include "perception/train/perception_bench.h"
#include "sim/sim_bench.h"
#include "vehicle/vehicle_bench.h"

namespace v2v::cli {
namespace {

struct BenchSimArgs {
  int sweeps = 20;
  int snippets = 100;
  std::string out = "bench_sim.json";
};

void RunBenchSim(const GlobalOptions& g, const BenchSimArgs& a) {
  sim::SimBenchOptions o;
  o.sweeps = a.sweeps;
  o.snippets = a.snippets;
  StagedProgress bar;
  o.progress = [&](const std::string& stage, int done, int total) { bar.Update(stage, done, total); };
  auto bench = sim::RunSimBench(LoadSimConfigOrThrow(g), o);
  bar.Finish();
  Check(bench.status());
  std::printf("\n");
  EmitBenchReport(*bench, sim::SimBenchTable(*bench), a.out, DescribeHostCpu(), 2);
}

void AddPerceptionBench(CLI::App* bench, const GlobalOptions& g) {
  auto* cmd = bench->add_subcommand("perception",
                                    "single-vehicle inference per stage on one core; the backbone's sparse first layer vs dense (same run)");
  auto o = std::make_shared<perception::PerceptionBenchOptions>();
  auto out = std::make_shared<std::string>("docs/bench/perception.json");
  cmd->add_option("--weights", o->weights, "single-vehicle model.pt")->capture_default_str();
  cmd->add_option("--frames", o->frames, "real test-split frames (one per snippet)")->capture_default_str()->check(CLI::Range(1, 1000));
  cmd->add_option("--reps", o->reps, "timed repetitions per frame and variant (median reported)")->capture_default_str()->check(CLI::Range(1, 1000));
  cmd->add_option("--threads", o->threads, "torch threads")->capture_default_str()->check(CLI::Range(1, 64));
  cmd->add_option("--out", *out, "JSON report")->capture_default_str();
  cmd->callback([&g, o, out] {
    const sim::SimConfig c = LoadSimConfigOrThrow(g);
    NeedWeights(o->weights);
    auto r = perception::BenchPerception(c, LoadGridOrThrow(g), *o);
    Check(r.status());
    EmitBenchReport(perception::ReportPerceptionBench(*r, *o), *out);
  });
}

void AddVehicleBench(CLI::App* bench, const GlobalOptions& g) {
  auto* cmd = bench->add_subcommand(
      "vehicle", "one vehicle's whole sweep on one core on real test frames, per stage (p50/p95); sensing apart; the 50 ms budget");
  auto o = std::make_shared<vehicle::VehicleBenchOptions>();
  auto method = std::make_shared<std::string>(aggregation::MethodName(o->method));
  auto out = std::make_shared<std::string>("docs/bench/vehicle.json");
  cmd->add_option("--method", *method, "the vehicle's method: " + aggregation::MethodNameList())->capture_default_str();
  cmd->add_option("--frames", o->frames, "test-split frames, one per snippet (the snippet's frame with the most senders)")
      ->capture_default_str()->check(CLI::Range(1, 1000));
  cmd->add_option("--reps", o->reps, "timed sweeps per frame")->capture_default_str()->check(CLI::Range(1, 1000));
  cmd->add_option("--senders", o->senders, "received messages to fuse per sweep (fewer where a frame has fewer SDVs in range)")
      ->capture_default_str()->check(CLI::Range(0, 15));
  cmd->add_option("--idle-ms", o->idle_ms, "sleep this long before each timed sweep, as a vehicle idles between its sweeps in a fleet")
      ->capture_default_str()->check(CLI::Range(0, 10000));
  cmd->add_flag("!--no-pin", o->pin, "do not bind the process to one CPU (threads may spread over the host)");
  AddSettingOptions(cmd, aggregation::MethodSettings(*o));
  cmd->add_option("--out", *out, "JSON report (empty: none)")->capture_default_str();
  cmd->callback([&g, o, method, out] {
    auto m = aggregation::ParseMethod(*method);
    Check(m.status());
    o->method = *m;
    const sim::SimConfig c = LoadSimConfigOrThrow(g);
    const auto r = WithProgress("bench vehicle " + *method, [&](auto progress) { return vehicle::BenchVehicle(c, LoadGridOrThrow(g), *o, progress); });
    EmitBenchReport(vehicle::ReportVehicleBench(r, *o), *out, r.host);
  });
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
    for (const std::string& w : {o->backbone_weights, o->fusion_weights, o->compare_weights}) NeedWeights(w);
    auto r = aggregation::BenchFusion(c, LoadGridOrThrow(g), *o);
    Check(r.status());
    EmitBenchReport(aggregation::ReportFusionBench(*r, *o), *out);
  });
}

}  // namespace

void AddBenchCommand(CLI::App& app, const GlobalOptions& g) {
  CLI::App* bench = app.add_subcommand("bench", "benchmarks whose numbers the README reports");
  bench->require_subcommand(1);
  auto* cmd = bench->add_subcommand("sim", "ray-casting throughput and dataset index generation time");
  auto a = std::make_shared<BenchSimArgs>();
  cmd->add_option("--sweeps", a->sweeps, "sweeps to time per thread count")->capture_default_str()->check(CLI::Range(1, 10000));
  cmd->add_option("--snippets", a->snippets, "snippets to index")->capture_default_str()->check(CLI::Range(1, 100000));
  cmd->add_option("--out", a->out, "JSON file to write")->capture_default_str();
  cmd->callback([&g, a] { RunBenchSim(g, *a); });
  AddBenchTransportCommands(bench);
  AddCodecCommands(app, bench, g);
  AddFusionBench(bench, g);
  AddPerceptionBench(bench, g);
  AddVehicleBench(bench, g);
}

}  // namespace v2v::cli
