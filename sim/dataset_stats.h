// Dataset statistics (`v2v sim stats`): SDV candidates per sample and LiDAR visibility of
// the scored objects (SDVs excluded), from the ego alone and from any SDV of the sample
// (all candidates are SDVs here), split by the paper's point-count bins.
#pragma once

#include <array>
#include <functional>
#include <string>
#include <vector>

#include "core/setting.h"
#include "sim/dataset.h"
#include "sim/sim_config.h"

namespace v2v::sim {

struct DatasetStatsOptions {
  Split split = Split::kVal;
  int snippets = 5;
  int samples_per_snippet = 3;
  int threads = 2;
};
// --snippets, --samples, --threads (core/setting.h; the split is not a setting).
std::vector<Setting> DatasetStatsSettings(DatasetStatsOptions& o);

// Point-count bins of the paper's visibility study: 0, 1-6, 7-20, > 20.
constexpr int kNumVisibilityBins = 4;
int VisibilityBin(int points);
const char* VisibilityBinName(int bin);

struct DatasetStats {
  int snippets = 0;
  int samples = 0;
  double candidates_mean = 0, candidates_variance = 0;
  int candidates_max = 0;
  int objects = 0;
  double points_per_object_ego_mean = 0;
  double points_per_object_ego_median = 0;
  std::array<int, kNumVisibilityBins> bins_ego{};
  std::array<int, kNumVisibilityBins> bins_any{};
  double share_zero_ego = 0, share_zero_any = 0;
};

DatasetStats ComputeDatasetStats(const SimConfig& config, const DatasetStatsOptions& options,
                                 const std::function<void(int, int)>& progress = nullptr);

std::string DatasetStatsToJson(const DatasetStats& stats);
std::string DatasetStatsTable(const DatasetStats& stats);

}  // namespace v2v::sim
