// QoS profiles as data: every policy our topics rely on, applied explicitly to both DDS
// vendors (their defaults differ, e.g. history depth and reliability of readers).
#pragma once

#include <cstdint>
#include <string>

#include "core/status.h"

namespace v2v::runtime {

enum class Reliability : uint8_t { kBestEffort = 0, kReliable = 1 };
enum class Durability : uint8_t { kVolatile = 0, kTransientLocal = 1 };

struct QosProfile {
  std::string name;
  Reliability reliability = Reliability::kBestEffort;
  Durability durability = Durability::kVolatile;
  int history_depth = 1;           // KEEP_LAST depth
  int64_t deadline_ns = 0;         // 0: infinite
  int64_t lifespan_ns = 0;         // 0: infinite
  int64_t latency_budget_ns = 0;   // 0: none
  int max_samples = 64;            // resource limits
  int64_t max_blocking_ns = 100'000'000;  // reliable writer blocking when the history is full
  // One partition for the endpoint ("": the default partition). Readers may use a wildcard
  // ("sdv_*"). Fast DDS sets it on a publisher/subscriber per partition, Cyclone on the endpoint.
  std::string partition;
};

// The profiles the runtime uses:
//  "sensor_stream": per-sweep frames (features, LiDAR, detections) — best effort, keep
//     last 4, 250 ms deadline (a 10 Hz sender that misses two sweeps is reported);
//     the radio has no ACKs, so DDS reliability must not hide modelled loss.
//  "control": fleet control — reliable, transient local, keep last 8.
//  "reliable_stream": reliable variant of sensor_stream for loopback benchmarks.
//  "ros2_objects": fused objects for a ROS 2 stack — reliable, volatile, keep last 1, as
//     Autoware publishes PredictedObjects (idl/ros2/README.md).
StatusOr<QosProfile> QosProfileByName(const std::string& name);
QosProfile SensorStreamQos();
QosProfile ControlQos();
QosProfile Ros2ObjectsQos();

}  // namespace v2v::runtime
