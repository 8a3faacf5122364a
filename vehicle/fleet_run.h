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
#include "vehicle/node_spec.h"

namespace v2v::vehicle {

struct FleetSpec {
  std::string config;  // experiment config ("" = built-in defaults)
  PipelineSpec pipeline;
  LinkSpec link;
  bool verify = false;  // recompute every vehicle's frames offline and require identical output
  bool score = true;    // score the detections online
  uint64_t seed = 300000;
  int sdvs = 5;
  int first_frame = 0;
  int frames = 50;
  double time_scale = 1.0;
  double startup_s = 0.0;  // 0: 3 s for synthetic, 5 + 1.5 per SDV otherwise
  std::string dds = "cyclone";  // cyclone, fastdds or mixed
  uint64_t payload_bytes = 30'000;
  std::string out = "out/fleet";
  // Fault injection, as the CLI takes it: "INDEX:SECONDS", "INDEX:AT:FOR", "INDEX:MS".
  std::vector<std::string> kills, stalls, skews;
  std::string topic_suffix;
  bool ros2_objects = false;
  std::string record_dir;    // each vehicle records DIR/vehicle_<id>.mcap
  std::string netns_prefix;  // node i in network namespace <prefix><i>
  std::string dds_config;    // vendor XML for every node
  std::string secure_pki;    // DDS Security with this fleet PKI directory ("" = plain DDS)
  std::string node_binary;   // the `v2v` binary the nodes run
  std::string pki_script;    // deploy/security/make_fleet_pki.sh, run where identities are missing
};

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
