// `v2v bench perception`: single-vehicle inference time per stage on real V2V-Sim frames
// (voxelise, backbone, output network, decode), and the backbone's sparse first layer
// against the dense one in the same process, alternating which runs first. Torch-free
// interface.
#pragma once

#include <string>
#include <vector>

#include "core/bench_report.h"
#include "core/setting.h"
#include "core/status.h"
#include "perception/bev_grid.h"
#include "sim/sim_config.h"

namespace v2v::perception {

struct PerceptionBenchOptions {
  std::string weights = "deploy/models/pretrain/model.pt";
  int frames = 10;   // real test-split frames (one per snippet)
  int reps = 5;      // timed repetitions per frame and variant
  int threads = 1;
};

// Its settings (core/setting.h): the CLI's flags and the report's "options".
std::vector<Setting> PerceptionBenchSettings(PerceptionBenchOptions& o);

struct PerceptionBenchResult {
  int frames = 0, reps = 0, threads = 1;
  double input_density = 0;  // share of non-zero BEV cells
  // Medians over frames x reps, milliseconds.
  double ms_voxelize = 0, ms_backbone_dense = 0, ms_backbone_sparse = 0, ms_first_layer_dense = 0,
         ms_first_layer_sparse = 0, ms_head = 0, ms_decode = 0;
  double max_abs_z_difference = 0;  // sparse vs dense backbone output
};

StatusOr<PerceptionBenchResult> BenchPerception(const sim::SimConfig& config, const BevGrid& grid,
                                                const PerceptionBenchOptions& options);

// docs/bench/perception.json and the per-stage table (medians, ms).
BenchReport ReportPerceptionBench(const PerceptionBenchResult& r, const PerceptionBenchOptions& o);

}  // namespace v2v::perception
