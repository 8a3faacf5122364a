// `v2v bench codec` on real data: the pretrained backbone's z and the sweeps of test-split
// frames (feature_maps.h), then every feature codec (raw, quant8 + zstd, the learned codec when
// its weights exist), rANS and Draco on them (compression/codec_bench.h), coding on one core.
// Torch-free interface.
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/setting.h"
#include "core/status.h"
#include "perception/bev_grid.h"
#include "sim/sim_config.h"

namespace v2v::perception {

struct CodecBenchRunOptions {
  int snippets = 10;
  int frame_stride = 50;
  std::string weights = "deploy/models/pretrain/model.pt";      // the backbone whose z is coded
  std::string codec_weights = "deploy/models/codec/model.pt";   // skipped if missing
  int codec_budget_bytes = 1398;  // the rate-targeted form's budget ("learned_sparse"); 0: not benched
  double link_mbps = 25;
  std::string dump_dir;  // non-empty: each codec's first message as DIR/NAME.v2vb
  // Non-empty ("val", "test", "test2"): the CLI also scores the shipped V2VNet on raw z and
  // through its codec at codec_budget_bytes on that split (aggregation's offline evaluation,
  // which this module cannot call): "accuracy" in the report, the AP loss with its interval.
  std::string accuracy_split;
  int accuracy_snippets = 20;
  std::function<void(const std::string& stage, int done, int total)> progress;
};
// Its settings (core/setting.h): the CLI's flags and the report's "options".
std::vector<Setting> CodecBenchRunSettings(CodecBenchRunOptions& o);

// docs/bench/codec.json without "host". NotFound when the backbone weights are missing.
StatusOr<nlohmann::json> RunCodecBench(const sim::SimConfig& c, const BevGrid& g, const CodecBenchRunOptions& o);

}  // namespace v2v::perception
