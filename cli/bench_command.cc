// `v2v bench ...`: measured numbers for the README (speed is measured here, never asserted
// in tests). Writes JSON and prints a table.
#include <cstdio>
#include <memory>

#include "aggregation/train/fusion_bench.h"
#include "cli/bench_output.h"
#include "cli/commands.h"
#include "cli/progress_bar.h"
#include "cli/setting_options.h"
#include "perception/train/perception_bench.h"
#include "sim/sim_bench.h"
#include "vehicle/vehicle_bench.h"

namespace v2v::cli {
void AddBenchCommand(CLI::App& app, const GlobalOptions& g) {
  CLI::App* bench = app.add_subcommand("bench", "benchmarks whose numbers the README reports");
  bench->require_subcommand(1);
  AddBenchSubcommand(bench, "sim", "ray-casting throughput and dataset index generation time", &sim::SimBenchSettings, "bench_sim.json",
           [&g](sim::SimBenchOptions o, const std::string& out) {
             StagedProgress bar;
             o.progress = [&](const std::string& stage, int done, int total) { bar.Update(stage, done, total); };
             auto r = sim::RunSimBench(LoadConfigOrThrow(g).sim, o);
             bar.Finish();
             Check(r.status());
             EmitBenchReport(*r, sim::SimBenchTable(*r), out, DescribeHostCpu(), 2);
           });
  AddBenchTransportCommands(bench);
  AddCodecCommands(app, bench, g);
  AddBenchSubcommand(bench, "fusion", "V2VNet at the receiver on one core: aggregation of 0..6 real feature maps + output network, vs No Fusion",
           &aggregation::FusionBenchSettings, "docs/bench/fusion.json", [&g](const aggregation::FusionBenchOptions& o, const std::string& out) {
             for (const std::string& w : {o.backbone_weights, o.fusion_weights, o.compare_weights}) NeedWeights(w);
             const vehicle::ExperimentConfig c = LoadConfigOrThrow(g);
             auto r = aggregation::BenchFusion(c.sim, c.grid, o);
             Check(r.status());
             EmitBenchReport(aggregation::ReportFusionBench(*r, o), out);
           });
  AddBenchSubcommand(bench, "perception", "single-vehicle inference per stage on one core; the backbone's sparse first layer vs dense (same run)",
           &perception::PerceptionBenchSettings, "docs/bench/perception.json",
           [&g](const perception::PerceptionBenchOptions& o, const std::string& out) {
             NeedWeights(o.weights);
             const vehicle::ExperimentConfig c = LoadConfigOrThrow(g);
             auto r = perception::BenchPerception(c.sim, c.grid, o);
             Check(r.status());
             EmitBenchReport(perception::ReportPerceptionBench(*r, o), out);
           });
  auto* vehicle = bench->add_subcommand(
      "vehicle", "one vehicle's whole sweep on one core on real test frames, per stage (p50/p95); sensing apart; the 50 ms budget");
  auto o = std::make_shared<vehicle::VehicleBenchOptions>();
  auto method = std::make_shared<std::string>(aggregation::MethodName(o->method));
  auto out = std::make_shared<std::string>("docs/bench/vehicle.json");
  vehicle->add_option("--method", *method, "the vehicle's method: " + aggregation::MethodNameList())->capture_default_str();
  AddSettingOptions(vehicle, vehicle::VehicleBenchSettings(*o));
  vehicle->add_option("--out", *out, "JSON report (empty: none)")->capture_default_str();
  vehicle->callback([&g, o, method, out] {
    CheckBenchOut(*out);
    auto m = aggregation::ParseMethod(*method);
    Check(m.status());
    o->method = *m;
    const vehicle::ExperimentConfig c = LoadConfigOrThrow(g);
    const auto r = WithProgress("bench vehicle " + *method, [&](auto progress) { return vehicle::BenchVehicle(c.sim, c.grid, *o, progress); });
    EmitBenchReport(vehicle::ReportVehicleBench(r, *o), *out, r.host);
  });
}

}  // namespace v2v::cli
