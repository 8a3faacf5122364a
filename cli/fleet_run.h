// One fleet run with its console output (`v2v fleet` and `v2v stress`).
#pragma once

#include <atomic>
#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "vehicle/fleet_run.h"

namespace v2v::cli {

struct FleetOutcome {
  nlohmann::json report;  // report.json as written
  bool all_ok = false;    // every node finished cleanly
  bool verified = true;   // false only when --verify found a difference
};

// Runs one fleet (vehicle::RunFleetSpec with this binary as the nodes', the config of --config),
// with a live progress line and the tables on stdout. Throws CommandError when it cannot run.
FleetOutcome RunFleetOnce(const GlobalOptions& g, vehicle::FleetSpec f, const std::atomic<bool>* interrupt);

}  // namespace v2v::cli
