// One fleet run, as `v2v fleet` and `v2v stress` make it: the SDVs (the snippet's recording
// vehicle and its nearest candidates), the fleet PKI for DDS Security, the online scorer,
// the launcher (runtime/fleet/fleet_launcher.h) starting one `v2v node --spec` per vehicle
// from the spec it writes to OUT/nodes/vehicle_<id>.json (node_spec.h), and the results
// (fleet_results.h) added to OUT/report.json.
#pragma once

#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "core/status.h"
#include "runtime/fleet/fleet_launcher.h"
#include "runtime/fleet/fleet_progress.h"
#include "vehicle/fleet_spec.h"
#include "vehicle/node_spec.h"

namespace v2v::vehicle {

struct FleetOutcome {
  std::string report_json;  // OUT/report.json as written
  std::string table;        // the launcher's table and the results' (markdown)
  bool all_ok = false;      // every node finished cleanly
  bool verified = true;     // false only when verify found a difference
};

struct FleetRunCallbacks {
  std::function<void(const std::string& line)> log;                 // what the run does, before it does it
  std::function<void(const runtime::FleetProgress&)> progress;      // while the nodes run
};

// Errors: bad options (frames past the snippet, a malformed fault), a fleet that cannot start.
StatusOr<FleetOutcome> RunFleetSpec(const FleetSpec& spec, const std::atomic<bool>* interrupt, const FleetRunCallbacks& callbacks = {});

// The node spec of vehicle `launch.id` in this fleet: the fleet's pipeline, link and run,
// and what the launcher settled for it. `pki`: the absolute fleet PKI directory ("" = plain).
NodeSpec FleetNodeSpec(const FleetSpec& fleet, const runtime::NodeLaunch& launch, const std::string& pki);

}  // namespace v2v::vehicle
