// The options `v2v node`, `v2v fleet` and `v2v stress` share (the pipeline and the link,
// bound to vehicle/node_spec.h's structs), and one fleet run with its console output.
#pragma once

#include <atomic>
#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "vehicle/fleet_run.h"

namespace v2v::cli {

// The models and method settings (aggregation/method.h), shared by every command that runs
// methods; `codec`: with --codec-weights.
void AddMethodOptions(CLI::App* cmd, aggregation::MethodOptions& o, bool codec);
void AddPipelineOptions(CLI::App* cmd, vehicle::PipelineSpec& p);
// Seed, SDVs, frames, time scale, vendor, output directory, topic suffix (fleet and stress).
void AddFleetShapeOptions(CLI::App* cmd, vehicle::FleetSpec& f);
// Defaults: runtime/link/link_model.h, a 200 ms window.
void AddLinkOptions(CLI::App* cmd, vehicle::LinkSpec& l);

struct FleetOutcome {
  nlohmann::json report;  // report.json as written
  bool all_ok = false;    // every node finished cleanly
  bool verified = true;   // false only when --verify found a difference
};

// Runs one fleet (vehicle::RunFleetSpec with this binary as the nodes', the config of --config),
// with a live progress line and the tables on stdout. Throws CommandError when it cannot run.
FleetOutcome RunFleetOnce(const GlobalOptions& g, vehicle::FleetSpec f, const std::atomic<bool>* interrupt);

}  // namespace v2v::cli
