// `v2v bench ...`: measured numbers for the README (speed is measured here, never asserted
// in tests). Writes JSON and prints a table.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "cli/host_json.h"
#include "cli/progress_bar.h"
#include "core/atomic_file.h"
#include "core/model_paths.h"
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
  std::unique_ptr<ProgressBar> bar;
  std::string stage;
  o.progress = [&](const std::string& s, int done, int total) {
    if (s != stage) {
      if (bar) bar->Finish();
      bar = std::make_unique<ProgressBar>(s, total);
      stage = s;
    }
    bar->Update(done);
  };
  auto bench = sim::RunSimBench(LoadSimConfigOrThrow(g), o);
  if (bar) bar->Finish();
  Check(bench.status());
  nlohmann::json j = *std::move(bench);
  const int near_actors = j["dense_scene"]["actors_within_100m"].get<int>();
  j["host"] = HostJson();
  Check(WriteFileAtomically(a.out, j.dump(2) + "\n"));
  const auto& r1 = j["raycast_threads_1"];
  const auto& r2 = j["raycast_threads_2"];
  std::printf("\n| measure (v2v bench sim) | value | target |\n|---|---|---|\n");
  std::printf("| ray casting, 1 core | %.1f M rays/s | >= 3 (goal 10) |\n", r1["mrays_per_s"].get<double>());
  std::printf("| 64x2048 sweep, dense scene, 1 thread | %.1f ms | <= 50 ms |\n", r1["ms_per_sweep"].get<double>());
  std::printf("| 64x2048 sweep, dense scene, 2 threads | %.1f ms | |\n", r2["ms_per_sweep"].get<double>());
  std::printf("| label/track index, %d snippets | %.1f s | <= 60 s |\n", a.snippets, j["index"]["seconds"].get<double>());
  std::printf("dense scene: %d actors within 100 m of the ego; %lld points per sweep\nwrote %s\n", near_actors,
              static_cast<long long>(r1["points_per_sweep"].get<int64_t>()), a.out.c_str());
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
    if (!std::filesystem::exists(ResolveModelPath(o->weights))) throw CommandError("weights not found: " + o->weights);
    auto r = perception::BenchPerception(c, LoadGridOrThrow(g), *o);
    Check(r.status());
    const double total = r->ms_voxelize + r->ms_backbone_sparse + r->ms_head + r->ms_decode;
    std::printf("%d frames x %d reps, %d thread(s), BEV input %.2f %% non-zero; medians in ms\n", r->frames, r->reps, r->threads,
                100 * r->input_density);
    std::printf("| stage | ms |\n|---|---|\n| voxelise | %.2f |\n| backbone (sparse first layer) | %.2f |\n"
                "| output network | %.2f |\n| decode + NMS | %.2f |\n| **inference** | **%.2f** |\n",
                r->ms_voxelize, r->ms_backbone_sparse, r->ms_head, r->ms_decode, total);
    std::printf("backbone dense %.2f ms vs sparse first layer %.2f ms (ratio %.2f); first layer alone %.2f vs %.2f ms; "
                "max |z difference| %.2g\n",
                r->ms_backbone_dense, r->ms_backbone_sparse, r->ms_backbone_sparse / std::max(1e-9, r->ms_backbone_dense),
                r->ms_first_layer_dense, r->ms_first_layer_sparse, r->max_abs_z_difference);
    nlohmann::json j{{"frames", r->frames}, {"reps", r->reps}, {"threads", r->threads}, {"weights", o->weights},
                     {"input_density", r->input_density},
                     {"ms", {{"voxelize", r->ms_voxelize}, {"backbone", r->ms_backbone_sparse}, {"output_network", r->ms_head},
                             {"decode", r->ms_decode}, {"inference", total}}},
                     {"backbone_dense_vs_sparse",
                      {{"ms_dense", r->ms_backbone_dense}, {"ms_sparse", r->ms_backbone_sparse},
                       {"ratio_sparse_over_dense", r->ms_backbone_sparse / std::max(1e-9, r->ms_backbone_dense)},
                       {"ms_first_layer_dense", r->ms_first_layer_dense}, {"ms_first_layer_sparse", r->ms_first_layer_sparse},
                       {"max_abs_z_difference", r->max_abs_z_difference}}}};
    j["host"] = HostJson();
    if (!out->empty()) Check(WriteFileAtomically(*out, j.dump(1) + "\n"));
  });
}

nlohmann::json QuantilesJson(const vehicle::StageQuantiles& q) {
  return {{"p50", q.p50}, {"p95", q.p95}, {"mean", q.mean}};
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
  cmd->add_option("--backbone", o->backbone_weights, "the single-vehicle network (model.pt)")->capture_default_str();
  cmd->add_option("--fusion-weights", o->fusion_weights, "V2VNet model.pt")->capture_default_str();
  cmd->add_option("--codec-weights", o->codec_weights, "the learned codec")->capture_default_str();
  cmd->add_option("--lidar-weights", o->lidar_weights, "LiDAR Fusion's detector")->capture_default_str();
  cmd->add_option("--out", *out, "JSON report (empty: none)")->capture_default_str();
  cmd->callback([&g, o, method, out] {
    auto m = aggregation::ParseMethod(*method);
    Check(m.status());
    o->method = *m;
    const sim::SimConfig c = LoadSimConfigOrThrow(g);
    ProgressBar bar("bench vehicle " + *method, o->frames);
    auto r = vehicle::BenchVehicle(c, LoadGridOrThrow(g), *o, [&](int d, int) { bar.Update(d); });
    bar.Finish();
    Check(r.status());
    std::printf("%s vehicle on %s%s: %d frames x %d sweeps, %.1f senders fused per sweep; thread CPU ms per sweep\n",
                r->method.c_str(), ToString(r->host).c_str(), r->pinned ? ", pinned to one CPU" : "", r->frames, o->reps,
                r->mean_senders);
    std::printf("| stage | p50 ms | p95 ms | mean ms |\n|---|---|---|---|\n");
    for (const auto& q : r->stages) std::printf("| %s | %.2f | %.2f | %.2f |\n", q.stage.c_str(), q.p50, q.p95, q.mean);
    std::printf("| **vehicle total (CPU)** | **%.1f** | **%.1f** | %.1f |\n| vehicle total (wall) | %.1f | %.1f | %.1f |\n",
                r->total_cpu.p50, r->total_cpu.p95, r->total_cpu.mean, r->total_wall.p50, r->total_wall.p95, r->total_wall.mean);
    std::printf("| sensing (V2V-Sim ray casting, the emulator's; apart) | %.1f | %.1f | %.1f |\n", r->sense.p50, r->sense.p95,
                r->sense.mean);
    std::printf("budget 50 ms per sweep on one core: %s (p50 %.1f ms = %.2fx the budget)\n",
                r->total_cpu.p50 <= 50 ? "held" : "NOT held", r->total_cpu.p50, r->total_cpu.p50 / 50.0);
    nlohmann::json stages;
    for (const auto& q : r->stages) stages[q.stage] = QuantilesJson(q);
    const nlohmann::json j{
        {"method", r->method}, {"host", HostJson(r->host)},
        {"pinned_to_one_cpu", r->pinned}, {"torch_threads", 1}, {"frames", r->frames}, {"reps", o->reps}, {"sweeps", r->sweeps},
        {"mean_senders", r->mean_senders}, {"total_ms_p50", r->total_cpu.p50}, {"total_ms_p95", r->total_cpu.p95},
        {"total_ms_mean", r->total_cpu.mean}, {"total_wall_ms", QuantilesJson(r->total_wall)}, {"stages", stages},
        {"sense_ms", QuantilesJson(r->sense)}, {"budget_ms", 50}, {"mean_message_bytes", r->mean_message_bytes},
        {"mean_points_per_sweep", r->mean_points_per_sweep}, {"mean_detections", r->mean_detections},
        {"weights", {{"backbone", o->backbone_weights}, {"fusion", o->fusion_weights}, {"codec", o->codec_weights}}}};
    if (!out->empty()) {
      Check(WriteFileAtomically(*out, j.dump(1) + "\n"));
      std::printf("wrote %s\n", out->c_str());
    }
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
