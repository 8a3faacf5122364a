// `v2v stress`: real fleets swept along one axis (channel rate, range, fragment loss, SDVs,
// fusion window, access jitter, codec lambda) for several methods — e.g. the paper's claim
// that compressed features fit a ~25 Mbps channel with 7 SDVs while raw features and LiDAR do
// not. Each point is one fleet run (fleet_run.h, injected: a test gives reports, `--from-
// reports` reads earlier ones); the sweep writes ROOT/stress.json, stress.md and two plots
// (share of in-range frames fused, and AP@0.7, against the axis).
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/setting.h"
#include "core/status.h"
#include "vehicle/fleet_run.h"

namespace v2v::vehicle {

struct StressAxis {
  const char* name;   // as --axis takes it
  const char* unit;   // "" for none
  const char* label;  // the plots' x axis
};
inline constexpr StressAxis kStressAxes[] = {
    {"rate", "Mbps", "channel rate (Mbps)"},        {"range", "m", "broadcast range (m)"},
    {"fragment-loss", "", "loss per 1400-byte fragment"}, {"sdvs", "SDVs", "SDVs in the fleet"},
    {"window", "ms", "fusion window (ms)"},          {"jitter", "ms", "channel access jitter sigma (ms)"},
    {"codec-lambda", "", "codec lambda (rate-distortion weight)"}};

struct StressSweepOptions {
  FleetSpec fleet;  // every point's base; fleet.out is the sweep's root
  std::vector<std::string> methods{"v2vnet+codec", "output", "lidar", "v2vnet"};
  std::string axis = "rate";
  std::vector<double> values{3, 6, 12, 25};
  std::string lambda_models = "deploy/models/codec_sweep";  // axis codec-lambda: manifest.json maps lambda to models
  std::string run_tag;  // made part of each point's topic suffix (isolates concurrent sweeps)
};

// --methods, --axis, --values, --lambda-models (core/setting.h): the CLI's flags and stress.json's "options".
std::vector<Setting> StressSettings(StressSweepOptions& o);

// One point's fleet: `method` at `value` of the axis on the radio link, its own out directory
// (ROOT/<method>_<value><unit>) and topics. Errors: unknown axis; codec-lambda without a model.
StatusOr<FleetSpec> StressPointSpec(const StressSweepOptions& o, const std::string& method, double value, int index);

// The report.json of one point's fleet (or an error, which ends the sweep).
using StressFleetRunner = std::function<StatusOr<nlohmann::json>(const FleetSpec& fleet, int index, int total)>;

// The report an earlier sweep's point left in OUT/report.json (`v2v stress --from-reports`):
// NotFound unless it is a fleet report.
StatusOr<nlohmann::json> ReadStressPointReport(const FleetSpec& point);

// Runs every method x value and writes the sweep's files; returns stress.md's table.
StatusOr<std::string> RunStressSweep(const StressSweepOptions& o, const StressFleetRunner& run);

}  // namespace v2v::vehicle
