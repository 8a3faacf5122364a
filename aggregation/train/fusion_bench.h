// `v2v bench fusion`: the receiver's per-sweep cost of V2VNet on one core — aggregation of
// 0..max_senders real decoded feature maps (a test frame's SDVs), then the output network
// and decoding — against No Fusion's output network in the same process. Torch-free interface.
#pragma once

#include <string>
#include <vector>

#include "core/bench_report.h"
#include "core/setting.h"
#include "core/status.h"
#include "perception/bev_grid.h"
#include "sim/sim_config.h"

namespace v2v::aggregation {

struct FusionBenchOptions {
  std::string backbone_weights = "deploy/models/pretrain/model.pt";
  std::string fusion_weights = "deploy/models/delay/model.pt";  // the final stage (v2vnet, then delay)
  int threads = 1;
  int reps = 10;
  int max_senders = 6;
  bool full_graph = false;  // also time the full graph with the same weights
  std::string compare_weights;  // optional: another V2VNet model.pt timed against fusion_weights, alternating
};

// Its settings (core/setting.h): the CLI's flags and the report's "options".
std::vector<Setting> FusionBenchSettings(FusionBenchOptions& o);

struct FusionBenchRow {
  int senders = 0;
  double ms_aggregation = 0, ms_output_network = 0, ms_decode = 0;  // aggregation: the model's topology
  double ms_aggregation_whole_map = 0;  // the same with messages on the whole map (V2VNetImpl::crop_to_overlap off)
  // With full_graph: ms_aggregation is the star's and this the full graph's (same weights); < 0: not measured.
  double ms_full_graph_aggregation = -1;
  // With compare_weights: the aggregation with those weights, and fusion_weights' in the same
  // alternating pairs (ms_aggregation is from its own pairs); < 0: not measured.
  double ms_aggregation_compare = -1, ms_aggregation_paired = -1;
};

struct FusionBenchResult {
  double ms_nofusion_output_network = 0, ms_nofusion_decode = 0;
  std::vector<FusionBenchRow> rows;
  int rounds = 0;
  bool model_full_graph = false;
};

StatusOr<FusionBenchResult> BenchFusion(const sim::SimConfig& c, const perception::BevGrid& g, const FusionBenchOptions& o);

// The result as docs/bench/fusion.json has it and as a markdown table with the ratio of each
// row's total to No Fusion's.
BenchReport ReportFusionBench(const FusionBenchResult& r, const FusionBenchOptions& o);

}  // namespace v2v::aggregation
