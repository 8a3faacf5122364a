// The V2V-Sim dataset: splits are seed ranges, a sample is (snippet seed, frame), and a
// dataset is its index — sweeps are regenerated deterministically on demand, so nothing
// but the index needs storing.
//
// Splits (defaults, deploy/configs/default.json "sim.dataset"): train = seeds 100000..,
// val = 200000.., test = 300000.., test2 = 400000..; frames first_frame, first_frame + stride, ... of each
// 25 s snippet.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/status.h"
#include "sim/sim_config.h"

namespace v2v::sim {

// kTest is the development split the project has scored between runs; kTest2 is held out
// and scored once per frozen recipe.
enum class Split { kTrain = 0, kVal = 1, kTest = 2, kTest2 = 3 };
const char* SplitName(Split s);
StatusOr<Split> ParseSplit(const std::string& name);
const SplitRange& SplitSeeds(const DatasetOptions& options, Split split);

struct Sample {
  uint64_t seed = 0;
  int frame = 0;
  int ego = 0;                  // recording vehicle
  std::vector<int> candidates;  // SDV candidates within 70 m
  int objects_in_region = 0;    // labelled objects (SDVs included)
};

struct DatasetIndex {
  Split split = Split::kTrain;
  int snippets = 0;
  std::vector<Sample> samples;
};

// Generates every snippet of the split (at most `max_snippets`; -1 = all) and indexes its
// samples with their labels. `progress(done, total)` is called after each snippet.
DatasetIndex BuildIndex(const SimConfig& config, Split split, int max_snippets = -1,
                        const std::function<void(int, int)>& progress = nullptr);

std::string IndexToJson(const DatasetIndex& index);

}  // namespace v2v::sim
