// A vehicle stack's own LiDAR and localisation as a node's sensor: sensor_msgs/PointCloud2 and
// nav_msgs/Odometry in ROS 2 layout on DDS (Autoware's topics by default), checked and decoded
// by runtime/node/ros2_sensor_input.h, each refusal counted.
//
// Poll() takes what arrived. Odometry first: each accepted pose goes into a pose history
// (bounded in time). Then clouds: a cloud waits until a pose at or after its stamp has
// arrived (localisers run faster than LiDARs), then becomes a sweep — its points, its start
// (the stamp) and the pose interpolated at the stamp — and Poll() returns its slot. A cloud
// still without a pose when kMaxPendingClouds newer ones wait, or older than every pose, is
// dropped as no_pose. Sweep indexes count periods from the first sweep (strictly increasing,
// also across a stream restart). Sweep(t) is the sweep starting nearest t within half a period
// (LiDAR stamps jitter).
//
// Readers are best effort (SensorDataQoS: drivers publish best effort; a best-effort reader
// matches reliable writers too), keep last 10 (1 s of a 10 Hz LiDAR), created at the first Poll(): a node subscribes
// when it starts running, so nothing queued while its models load arrives stale (and a driver
// that waits for a subscriber waits for a running node). Not thread-safe: one caller (the
// node's loop).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "core/status.h"
#include "runtime/node/ros2_sensor_input.h"
#include "runtime/node/sensor_source.h"
#include "runtime/transport/transport.h"

namespace v2v::runtime {

struct DdsSensorOptions {
  Vendor vendor = Vendor::kCyclone;
  TransportOptions transport;
  std::string cloud_topic = "/sensing/lidar/concatenated/pointcloud";  // ROS 2 names (DDS: rt/...)
  std::string odometry_topic = "/localization/kinematic_state";
  int64_t period_ns = 100'000'000;  // the LiDAR's
  RotatedBox footprint;             // the vehicle's own box in its frame
  SensorInputLimits limits;
  size_t max_sweeps = 16;                     // kept for Sweep() (the pipeline's past sweeps)
  int64_t pose_history_ns = 10'000'000'000;  // odometry kept for EgoPose()
};

class DdsSensorSource final : public SensorSource {
 public:
  static constexpr size_t kMaxPendingClouds = 4;

  static StatusOr<std::unique_ptr<DdsSensorSource>> Create(const DdsSensorOptions& options);
  ~DdsSensorSource() override;

  bool IsLive() const override { return true; }
  // Takes the arrived samples; the sweeps that became available, in start order.
  StatusOr<std::vector<SweepSlot>> Poll() override;
  // Whether both readers (subscribed by a Poll()) see a writer.
  bool Matched() const;

  int64_t SweepPeriodNs() const override;
  const std::vector<SweepSlot>& Schedule() const override;  // the sweeps so far
  // Interpolated between the two poses around t; the nearest one outside them.
  Se2 EgoPose(int64_t t_ns) const override;
  StatusOr<SensorSweep> Sweep(int64_t start_ns) override;
  RotatedBox EgoFootprint() const override;

  struct Counters {
    uint64_t clouds = 0, poses = 0;  // accepted
    uint64_t restarts = 0;           // a stream jumped back by more than StampOrder::kRestartNs
    std::array<uint64_t, kNumSensorInputRejects> rejected{};
  };
  const Counters& counters() const;
  // Refusals by reason name, as node summaries report them.
  std::vector<std::pair<std::string, uint64_t>> Rejections() const override;

 private:
  DdsSensorSource() = default;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace v2v::runtime
