// VehicleNode: one SDV as one process. Per sweep of its own LiDAR (the times its
// SensorSource schedules: V2V-Sim's trigger times in emulation):
//   at sweep end       : processor->Produce -> FeatureFrame / LidarFrame / shared
//                        DetectionFrame (pose, sweep start, CRC filled here) -> publish;
//   continuously       : take frames of all three kinds from DDS -> validate (drop with a
//                        counted reason) -> link model (this receiver's radio);
//   at the deadline    : link outcomes -> fusion window -> processor->Fuse -> DetectionFrame
//                        (and, for a ROS 2 stack, the same as Autoware PredictedObjects).
// Everything is scheduled on the sim clock, so results do not depend on host speed as long
// as deadlines are met (misses are counted). A live sensor (SensorSource::IsLive: a vehicle's
// own LiDAR and localiser) runs the node on the wall clock instead: each sweep is published
// when it arrives (its lateness counted from its arrival), fused at its start + the window,
// and the run ends after NodeOptions::max_sweeps sweeps or at Stop(). Writes one JSON line per sweep and a summary
// line at the end (docs/runtime.md lists the fields). Stop() (e.g. from SIGTERM) ends the
// loop after the current event; DDS entities are deleted on destruction.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/status.h"
#include "runtime/link/link_model.h"
#include "runtime/messages.h"
#include "runtime/node/sensor_source.h"
#include "runtime/node/sweep_processor.h"
#include "runtime/record/foxglove_scene.h"
#include "runtime/transport/transport.h"
#include "runtime/validation.h"
#include "runtime/window/fusion_window.h"

namespace v2v::runtime {

struct NodeOptions {
  uint32_t id = 0;                 // this SDV's id (the sender id of what it publishes)
  std::vector<uint32_t> fleet;     // all SDV ids (known senders); empty: any
  int64_t epoch_unix_ns = 0;       // wall time of sim time 0
  double time_scale = 1.0;
  Vendor vendor = Vendor::kCyclone;
  TransportOptions transport;
  std::string topic_suffix;        // appended to topic names (isolates test runs)
  // A directory the fleet's nodes share (runtime/node/writer_registry.h): this node names its
  // writers there and pins each id of `fleet` to the writers its file names. Empty: ids bind
  // first-come (sender_bindings.h).
  std::string writer_registry_dir;
  LinkOptions link;             // receiver id and seed are set by the node
  WindowOptions window{kNodeDeadlineNs, 300'000'000};
  ValidationLimits limits;
  double max_sender_rate_hz = 20.0;   // per sender, sim time: twice the sweep rate
  double max_sender_burst = 5.0;
  int64_t miss_tolerance_ns = 20'000'000;  // lateness (sim) beyond which an event is a deadline miss
  std::string metrics_path;        // JSON lines; empty: none
  // ROS 2 topic (e.g. /perception/object_recognition/objects) on which the fused detections
  // also go as Autoware PredictedObjects (runtime/predicted_objects.h); empty: not published.
  std::string ros2_objects_topic;
  double ros2_min_score = 0;  // PredictedObjectsOptions::min_score
  // A live sensor: end after this many sweeps (0: run until Stop()). Its clock is the wall
  // clock, so epoch_unix_ns must be 0 and time_scale 1.
  int max_sweeps = 0;
  // An MCAP recording of the run (runtime/record/node_recorder.h); empty: none. mcap_run_json
  // (a JSON object: what the run is) goes on its /run channel.
  std::string mcap_path;
  std::string mcap_run_json = "{}";
  size_t mcap_max_points = 8192;  // of each recorded sweep (every k-th point)
  // What the recording draws as ground truth for sweep `frame`, in the vehicle's frame at its
  // start; unset: none (only a simulated sensor knows it). Called at the sweep's deadline.
  std::function<std::vector<GroundTruthBox>(int frame)> ground_truth;
};

// Every sample DDS handed the node, followed to where it ended. The stages add up:
//   received  = rejected + link_dropped + in_link_at_end + delivered
//   delivered = window_dropped + replaced + fused + held_at_end
// and of the fused, `fused_unused` were dropped by the processor (fuse_rejected: did not
// decode, no overlap, ...). DDS's own losses (a reader's history overwritten, resource
// limits) happen before the node sees a sample and are reported beside.
struct SampleAccounting {
  uint64_t own_samples = 0;  // this node's own, handed back by DDS (not received)
  uint64_t received = 0, rejected = 0;
  uint64_t link_dropped = 0, in_link_at_end = 0, delivered = 0;
  uint64_t window_dropped = 0;  // duplicate + out of order + stale (runtime/window/fusion_window.h)
  uint64_t replaced = 0, held_at_end = 0, fused = 0, fused_unused = 0;
  uint64_t dds_lost = 0, dds_rejected = 0;
  // Sequence numbers of senders' own (bound) writers that never reached the node: lost or
  // overwritten in DDS before it took them (KEEP_LAST histories report no loss), or never sent.
  uint64_t unseen = 0;
  bool Balanced() const {
    return received == rejected + link_dropped + in_link_at_end + delivered &&
           delivered == window_dropped + replaced + fused + held_at_end && fused_unused <= fused;
  }
};

struct NodeSummary {
  uint32_t id = 0;
  int sweeps = 0;
  uint64_t sent_frames = 0, sent_bytes = 0;
  uint64_t received_samples = 0, received_bytes = 0;
  uint64_t fused_frames = 0;
  uint64_t deadline_misses = 0;
  RejectCounters rejects;
  std::array<uint64_t, 4> link_drops{};  // by LinkDrop
  WindowCounters window;
  std::vector<double> arrival_latency_ms;  // modelled arrival - ready
  std::vector<double> delta_t_ms;          // fused frames
  std::vector<double> e2e_latency_ms;      // sim time from sweep end to its DetectionFrame published
  double cpu_ms_publish = 0, cpu_ms_receive = 0, cpu_ms_fuse = 0;  // publish/fuse include the processor
  std::vector<std::pair<std::string, double>> stage_cpu_ms;       // the processor's stages
  std::vector<std::pair<std::string, uint64_t>> fuse_rejected;    // inputs the processor dropped
  std::vector<std::pair<std::string, uint64_t>> sensor_rejected;  // own sensor input the source refused
  std::string record_error;  // why the MCAP recording stopped, if it did
  uint64_t pinned_senders = 0;  // fleet peers pinned to their named writers (writer_registry.h)
  uint64_t sender_rebinds = 0;  // sender ids taken over by a new writer after their writer fell silent (sender_bindings.h)
  SampleAccounting accounting;
  bool stopped_early = false;
};

class VehicleNode {
 public:
  // `sensor` gives the node its sweep times, period and poses (the processor reads its
  // points); it must outlive the node. Runs the sweeps of sensor.Schedule(), or a live
  // sensor's as they arrive.
  static StatusOr<std::unique_ptr<VehicleNode>> Create(const NodeOptions& options, SensorSource& sensor,
                                                       std::unique_ptr<SweepProcessor> processor);
  ~VehicleNode();

  // Runs all sweeps (blocking). Returns the summary; kUnavailable on transport failure.
  StatusOr<NodeSummary> Run();
  // Thread- and signal-safe: ends Run() after the current event.
  void Stop() { stop_.store(true); }

 private:
  VehicleNode() = default;
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::atomic<bool> stop_{false};
};

std::string NodeSummaryToJson(const NodeSummary& s);

}  // namespace v2v::runtime
