// A fleet run's spec: what `v2v fleet` runs (vehicle/fleet_run.h). Its settings are declared
// once (FleetSettings, core/setting.h) for the CLI's flags, the spec file and the report:
// every run writes OUT/fleet.json, and `v2v fleet --spec OUT/fleet.json` runs it again.
// The pipeline and link are the node spec's (vehicle/node_settings.h), under "pipeline" and
// "link" as in a node spec.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/setting.h"
#include "core/status.h"
#include "vehicle/node_spec.h"

namespace v2v::vehicle {

struct FleetSpec {
  std::string config;  // experiment config ("" = built-in defaults)
  PipelineSpec pipeline;
  LinkSpec link;
  bool verify = false;  // recompute every vehicle's frames offline and require identical output
  bool score = true;    // score the detections online
  bool prerender = false;  // each node ray-casts its sweeps before the epoch (NodeSpec::prerender)
  uint64_t seed = 300000;
  int sdvs = 5;
  int first_frame = 0;
  int frames = 50;
  double time_scale = 1.0;
  double startup_s = 0.0;  // 0: 3 s for synthetic, 5 + 1.5 per SDV (+ the pre-render) otherwise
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


// The spec's top-level keys (not "pipeline" and "link"; not node_binary and pki_script,
// which belong to the process that runs it).
std::vector<Setting> FleetSettings(FleetSpec& f);

// Every setting in range and the settings' combinations: what a run would refuse before it starts.
Status ValidateFleetSpec(const FleetSpec& f);
std::string FleetSpecToJson(const FleetSpec& f);
// Unknown keys and values of the wrong type are errors; missing keys keep their defaults.
StatusOr<FleetSpec> FleetSpecFromJson(const std::string& text);
StatusOr<FleetSpec> ReadFleetSpec(const std::string& path);

}  // namespace v2v::vehicle
