// What one vehicle process runs — every setting of `v2v node` — as a struct and as the
// documented node spec, a JSON object (docs/node_spec.md; `v2v node --spec FILE`). The
// fleet launcher writes one spec per vehicle and starts `v2v node --spec`, so no library
// re-assembles command-line flags. Keys are the struct's field names; a missing key keeps
// its default; an unknown key, a wrong type or an out-of-range value is an error.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "core/status.h"
#include "runtime/window/fusion_window.h"
#include "vehicle/vehicle_pipeline.h"

namespace v2v::vehicle {

// What a node runs per sweep ("pipeline" in the spec).
struct PipelineSpec {
  // aggregation/method.h's names, or "synthetic" (fixed-size random frames, no perception).
  std::string method = "v2vnet+codec";
  PipelineOptions options;  // weights, Draco bits, Output Fusion's thresholds, torch threads
  bool sync_triggers = false;  // every SDV sweeps at the frame time (sim.sdv.max_trigger_offset_s = 0)
};

// The radio link and the fusion window ("link"; defaults: runtime/link/link_model.h).
struct LinkSpec {
  std::string link = "radio";  // ideal, radio or trace
  double rate_scale = 1.0;
  double rate_mbps = 0.0;     // > 0: flat rate instead of the distance table
  double range_m = 0.0;       // > 0: broadcast range
  double fragment_loss = -1;  // >= 0: flat fragment error rate (1400-byte fragments)
  double jitter_ms = -1;      // >= 0: Gaussian access jitter sigma
  double window_ms = runtime::kNodeDeadlineNs * 1e-6;  // deadline after the receiver's sweep start (why 150 ms: fusion_window.h)
};

// A `--sensor sim --prerender` node ray-casts its schedule before the epoch only up to this
// many sweeps (plus their history): ~2 MB each in memory; longer runs cast live.
inline constexpr int kMaxPrerenderedSweeps = 600;

struct NodeSpec {
  std::string config;  // experiment config file ("" = built-in defaults)
  PipelineSpec pipeline;
  LinkSpec link;
  uint64_t seed = 300000;  // the V2V-Sim scenario
  uint32_t id = 0;         // this vehicle's actor id
  std::vector<uint32_t> fleet;  // every SDV's id (known senders)
  int first_frame = 0;
  int frames = 50;          // sensor dds: 0 = until stopped
  int64_t epoch_ns = 0;     // Unix ns of sim time 0; 0 = 1 s from the start
  double time_scale = 1.0;  // sim seconds per wall second
  std::string dds = "cyclone";
  int domain = 0;
  std::string dds_config;  // vendor XML ("" = the built-in loopback config)
  uint64_t payload_bytes = 30'000;  // synthetic frames
  std::string metrics;  // JSON-lines metrics file
  std::string topic_suffix;
  std::string writer_registry;  // directory the fleet's nodes share (runtime/node/writer_registry.h)
  std::string secure;           // fleet PKI directory ("" = plain DDS)
  std::string ros2_objects;     // ROS 2 topic for Autoware PredictedObjects ("" = none)
  double ros2_min_score = 0;
  std::string sensor = "sim";   // sim, dds or recording
  bool prerender = false;       // sensor sim: ray-cast the whole schedule before the epoch
  std::string recording;        // sensor recording: the sweep recording directory
  std::string record_sweeps;    // also write the sensed sweeps as a recording here
  std::string mcap;             // record the run as MCAP here
  std::string cloud_topic = "/sensing/lidar/concatenated/pointcloud";  // sensor dds
  std::string odometry_topic = "/localization/kinematic_state";        // sensor dds
  double footprint_length_m = 4.8, footprint_width_m = 2.0;            // sensor dds: the own box
  double sensor_period_ms = 100;                                       // sensor dds
};

// Checks what the CLI's validators check, for specs read from files: enumerations, ranges,
// topic names, and the combinations a node refuses (--secure with rt/ topics).
Status ValidateNodeSpec(const NodeSpec& s);

std::string NodeSpecToJson(const NodeSpec& s);
// Parses and validates.
StatusOr<NodeSpec> NodeSpecFromJson(const std::string& json);
StatusOr<NodeSpec> ReadNodeSpec(const std::string& path);

// "" or why `name` is not a ROS 2 topic name as rcl accepts it: "/" then "/"-separated
// tokens of [A-Za-z0-9_], none empty or starting with a digit.
std::string Ros2TopicNameError(const std::string& name);
// "LxW" in metres, each in (0, 100): "4.8x2.0" -> {4.8, 2.0}.
StatusOr<std::pair<double, double>> ParseFootprint(const std::string& s);
// "1,4,7" -> {1, 4, 7} (empty tokens skipped).
StatusOr<std::vector<uint32_t>> ParseVehicleIds(const std::string& s);

}  // namespace v2v::vehicle
