// SimBench: what `v2v bench sim` measures — LiDAR ray casting in a dense scene (twice the
// configured traffic, the configured 64 x 2048 LiDAR) on 1 and 2 threads, and building the
// label/track index of the train split's first snippets. Results as docs/bench's JSON:
// dense_scene, raycast_threads_1, raycast_threads_2, index. Wall time of this process.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/setting.h"
#include "core/status.h"
#include "sim/sim_config.h"

namespace v2v::sim {

struct SimBenchOptions {
  int sweeps = 20;     // timed sweeps per thread count (after one warm-up)
  int snippets = 100;  // indexed
  // Called as each stage advances: its label, units done, units in all.
  std::function<void(const std::string& stage, int done, int total)> progress;
};
// Its settings (core/setting.h): the CLI's flags and the report's "options".
std::vector<Setting> SimBenchSettings(SimBenchOptions& o);

// kInvalidArgument for sweeps or snippets < 1.
StatusOr<nlohmann::json> RunSimBench(const SimConfig& config, const SimBenchOptions& options);
// The README's table of such a report: rays per second, sweep times, index time, the scene.
std::string SimBenchTable(const nlohmann::json& report);

}  // namespace v2v::sim
