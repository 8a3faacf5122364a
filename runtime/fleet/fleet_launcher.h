// The fleet launcher (`v2v fleet`): starts one node process per SDV of a V2V-Sim scenario,
// all on one sim-clock epoch (the command line comes from FleetOptions::node_command: the
// CLI's syntax stays in cli/), watches them, survives any child's crash (it is
// reported, the others go on), never leaves orphans (children die with the launcher via
// PR_SET_PDEATHSIG, and are SIGTERMed / SIGKILLed on timeout or interrupt), and
// aggregates the nodes' metrics into one report.
#pragma once

#include <sys/types.h>

#include <atomic>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "core/status.h"
#include "runtime/fleet/fleet_progress.h"

namespace v2v::runtime {

// What the launcher settles for one node; FleetOptions::node_command makes its command line.
struct NodeLaunch {
  uint32_t id = 0;
  size_t index = 0;                 // in FleetOptions::sdvs
  std::vector<uint32_t> fleet;      // every SDV id
  std::string vendor;               // cyclone | fastdds (FleetOptions::dds "mixed": alternating)
  int64_t epoch_unix_ns = 0;        // wall time of sim time 0 by this node's clock (skew applied)
  std::string metrics_path;         // OUT/node_<id>.jsonl: the launcher follows and aggregates it
  std::string writer_registry_dir;  // OUT/writers (runtime/node/writer_registry.h)
  std::string mcap_path;            // record_dir/vehicle_<id>.mcap; "" without record_dir
  std::string ros2_objects_topic;   // Ros2ObjectsTopic(...); "" without ros2_objects
};

struct FleetOptions {
  // The node process for one vehicle (argv; argv[0] is looked up on PATH). Required.
  std::function<std::vector<std::string>(const NodeLaunch&)> node_command;
  uint64_t seed = 300000;          // for the report (the nodes get it from node_command)
  std::vector<uint32_t> sdvs;      // vehicle ids (the first is the recording vehicle)
  int first_frame = 0;
  int num_frames = 50;
  int64_t sweep_period_ns = 100'000'000;  // the scenario's (frame rate); the run's length and epoch
  double time_scale = 1.0;
  double startup_s = 3.0;          // wall time for processes to start and discover
  std::string dds = "cyclone";     // cyclone | fastdds | mixed (alternating per node)
  std::string method = "v2vnet+codec";  // for the report
  size_t payload_bytes = 30'000;        // for the report (synthetic method only)
  std::string link = "radio";      // for the report: ideal | radio | trace
  std::string topic_suffix;        // isolates concurrent fleets (the scorer's, Ros2ObjectsTopic)
  // Each node also publishes Autoware PredictedObjects on Ros2ObjectsTopic(topic_suffix, id).
  bool ros2_objects = false;
  std::string record_dir;          // non-empty: each node records <record_dir>/vehicle_<id>.mcap
  std::string netns_prefix;        // non-empty: node i runs in network namespace <prefix><i> (ip netns exec)
  std::string out_dir;             // node_<id>.jsonl, node_<id>.log, report.json
  std::vector<std::pair<size_t, double>> kill_after;  // (sdv index, wall seconds after start): SIGKILL
  struct Stall {
    size_t index = 0;
    double at_s = 0, for_s = 0;  // SIGSTOP at at_s wall seconds after start, SIGCONT for_s later
  };
  std::vector<Stall> stalls;
  std::vector<std::pair<size_t, double>> clock_skew_ms;  // (sdv index, ms): that node's clock runs ahead (> 0) or behind
};

// The ROS 2 topic of vehicle `id`'s objects in a fleet: one ROS namespace per vehicle,
// /v2v<suffix>/vehicle_<id>/perception/object_recognition/objects (suffix characters other
// than letters, digits and _ become _).
std::string Ros2ObjectsTopic(const std::string& topic_suffix, uint32_t id);

struct NodeResult {
  uint32_t id = 0;
  pid_t pid = 0;
  int exit_code = -1;     // when it exited normally
  int term_signal = 0;    // when a signal ended it
  bool killed_by_launcher = false;
  bool stalled_by_launcher = false;
  std::string summary_json;  // the node's summary line ("" if it wrote none)
};

struct FleetReport {
  std::vector<NodeResult> nodes;
  std::string json;   // the aggregated report (also written to out_dir/report.json)
  std::string table;  // human-readable summary
  bool all_ok = false;
};

// Runs the fleet to completion. `interrupt` (e.g. set by SIGINT) stops it early;
// `progress`, if set, is called about once a second while the nodes run, with where they
// stand (runtime/fleet/fleet_progress.h).
StatusOr<FleetReport> RunFleet(const FleetOptions& options, const std::atomic<bool>* interrupt = nullptr,
                               const std::function<void(const FleetProgress&)>& progress = {});

}  // namespace v2v::runtime
