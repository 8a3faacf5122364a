// One `v2v fleet` run as a function, shared by `v2v fleet` and `v2v stress`: the options a
// node needs (pipeline, link), the fleet's own, and the run itself (SDV selection, online
// scorer, launcher, results).
#pragma once

#include <atomic>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "vehicle/vehicle_pipeline.h"

namespace v2v::cli {

// What a node runs per sweep (`v2v fleet` passes them on to every node).
struct PipelineArgs {
  std::string method = "v2vnet+codec";
  vehicle::PipelineOptions options;
  bool sync_triggers = false;

  void Add(CLI::App* cmd);
  std::vector<std::string> NodeArgs() const;  // the node arguments that reproduce these options
  sim::SimConfig Config(const GlobalOptions& g) const;
};

// The radio link and the fusion window (defaults: runtime/link/link_model.h, 200 ms window).
struct LinkArgs {
  std::string link = "radio";
  double rate_scale = 1.0;
  double rate_mbps = 0.0;      // > 0: flat rate instead of the distance table
  double range_m = 0.0;        // > 0: broadcast range
  double fragment_loss = -1;   // >= 0: flat fragment error rate (1400-byte fragments)
  double jitter_ms = -1;       // >= 0: Gaussian access jitter sigma
  double window_ms = 200;      // deadline after the receiver's sweep start

  void Add(CLI::App* cmd);
  std::vector<std::string> NodeArgs() const;
};

struct FleetArgs {
  PipelineArgs pipeline;
  LinkArgs link;
  bool verify = false;
  bool score = true;
  uint64_t seed = 300000;
  int sdvs = 5;
  int first_frame = 0;
  int frames = 50;
  double time_scale = 1.0;
  double startup_s = 0.0;
  std::string dds = "cyclone";
  size_t payload_bytes = 30'000;
  std::string out = "out/fleet";
  std::vector<std::string> kills;
  std::vector<std::string> stalls;  // INDEX:AT:SECONDS
  std::vector<std::string> skews;   // INDEX:MS
  std::string topic_suffix;
  bool ros2_objects = false;
  std::string record_dir;
  std::string netns_prefix;  // node i in network namespace <prefix><i> (deploy/netns/fleet_netns.sh)
  std::string dds_config;    // vendor XML for every node (default: the built-in loopback config)
  std::string secure_pki;    // DDS Security with this fleet PKI directory ("" = plain DDS)
};

struct FleetOutcome {
  nlohmann::json report;  // report.json as written
  bool all_ok = false;    // every node finished cleanly
  bool verified = true;   // false only when --verify found a difference
};

// Runs one fleet, prints its tables, writes out/report.json. Throws CommandError on bad
// options or when the fleet cannot start.
FleetOutcome RunFleetOnce(const GlobalOptions& g, const FleetArgs& a, const std::atomic<bool>* interrupt);

}  // namespace v2v::cli
