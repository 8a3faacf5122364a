// `v2v bench vehicle`: one vehicle's whole sweep, as its node runs it, on one core and on
// real test-split frames (consecutive sweeps, each with new poses and messages, as in a
// fleet) — voxelise, backbone, encode of its own message; decode of the
// senders' received messages, aggregation, output network with decode + NMS — through the
// one implementation (aggregation/fusion_method.h). Sensing (V2V-Sim ray casting, the
// emulator's cost, not the vehicle's) is timed and reported apart. Torch-free interface.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "aggregation/method.h"
#include "core/host_cpu.h"
#include "core/setting.h"
#include "core/status.h"
#include "core/bench_report.h"
#include "perception/bev_grid.h"
#include "sim/sim_config.h"

namespace v2v::vehicle {

struct VehicleBenchOptions : aggregation::MethodOptions {
  aggregation::Method method = aggregation::Method::kV2VNetCodec;
  int frames = 10;    // test-split snippets
  int reps = 5;       // timed sweeps per snippet, consecutive frames from its busiest (after one untimed warm-up sweep of the run)
  int senders = 6;    // messages the receiver's window hands over (fewer where a frame has fewer SDVs in range)
  bool pin = true;    // bind the process to the CPU it starts on: "one core" for every thread torch may start
  int idle_ms = 0;    // sleep between timed sweeps, as a node idles until its next sweep (caches and clocks go cold)
  std::string baseline = "fp32";  // the precision timed beside `precision` in the same run (fp32 or bf16)
};

// Every setting but the method (core/setting.h): the CLI's flags and the report's "options".
std::vector<Setting> VehicleBenchSettings(VehicleBenchOptions& o);

struct StageQuantiles {
  std::string stage;
  double p50 = 0, p95 = 0, mean = 0;  // thread CPU ms per sweep
};

struct VehicleBenchResult {
  HostCpu host;
  std::string method;
  int frames = 0, sweeps = 0;  // sweeps = frames x reps
  double mean_senders = 0;
  bool pinned = false;
  // Every stage of the vehicle's budget (voxelize, backbone, encode, decode, aggregate, head),
  // then the total of them; sensing apart.
  std::vector<StageQuantiles> stages;
  StageQuantiles total_cpu, total_wall, sense;
  double mean_message_bytes = 0;   // of the vehicle's own message
  double mean_points_per_sweep = 0;  // of its own LiDAR sweep
  double mean_detections = 0;      // it publishes
  std::string precision;           // of the dense convs (MethodOptions::precision, resolved)
  // Where `precision` is not the baseline's: the baseline path's stages and total, timed in
  // the same run on the same frames, sweep for sweep (empty / zero otherwise).
  std::string baseline;  // its precision, e.g. "fp32"
  std::vector<StageQuantiles> baseline_stages;
  StageQuantiles baseline_total_cpu;
};

StatusOr<VehicleBenchResult> BenchVehicle(const sim::SimConfig& config, const perception::BevGrid& grid,
                                          const VehicleBenchOptions& options,
                                          const std::function<void(int done, int total)>& progress = {});

// docs/bench/vehicle.json (its "host" is the caller's to add: r.host, described before
// pinning) and the per-stage table with the 50 ms budget line.
BenchReport ReportVehicleBench(const VehicleBenchResult& r, const VehicleBenchOptions& o);

}  // namespace v2v::vehicle
