// A LiDAR driver's PointCloud2 and a localiser's Odometry (ROS 2 layout, runtime/ros2_messages.h)
// turned into what a node senses (runtime/node/sensor_source.h), after checks: nothing from
// the network is trusted, and every refusal has a counted reason.
//
// Clouds: fields x, y, z as float32 (count 1) and intensity as float32 in [0, 1] or uint8
// (scaled by 1/255), found by name at their offsets; other fields (per-point time, ring,
// return type) are ignored. Little-endian only. Points with a non-finite coordinate are
// skipped (is_dense false is allowed). Points are taken as given in the vehicle frame.
// Odometry: a finite position within bounds and a unit quaternion (|q| within 1e-3); the
// planar pose is its x, y and yaw. Stamps must increase per stream.
#pragma once

#include <cstdint>
#include <vector>

#include "core/se2.h"
#include "runtime/node/sensor_source.h"
#include "runtime/ros2_messages.h"

namespace v2v::runtime {

// Frozen values (reports use them).
enum class SensorInputReject : uint8_t {
  kNone = 0,
  kBadFields = 1,      // x, y, z (float32) or intensity (float32 / uint8) missing or of another type
  kBadLayout = 2,      // empty, big-endian, point_step / row_step / data size inconsistent
  kTooManyPoints = 3,  // width x height above the limit (checked before anything is read)
  kNonFinitePose = 4,
  kPoseOutOfBounds = 5,  // |position| too large or quaternion not unit
  kOutOfOrder = 6,       // stamp not later than the stream's previous one
  kNoPose = 7,           // a cloud no odometry arrived for (runtime/node/dds_sensor_source.h)
};
constexpr int kNumSensorInputRejects = 8;
const char* SensorInputRejectName(SensorInputReject r);

struct SensorInputLimits {
  uint64_t max_points = 400'000;
  double max_abs_position_m = 1e5;
};

SensorInputReject DecodePointCloud2(const ros2::PointCloud2& cloud, const SensorInputLimits& limits,
                                    std::vector<SensorPoint>* points);
SensorInputReject DecodeOdometry(const ros2::Odometry& odometry, const SensorInputLimits& limits, Se2* pose);

// Per stream: a stamp is accepted only if later than the last accepted one. A stamp more
// than kRestartNs before it restarts the stream instead (a driver restart, a replay looping,
// or the true stream after one sample from the far future): the caller drops what it holds
// of the stream and takes the sample.
class StampOrder {
 public:
  static constexpr int64_t kRestartNs = 1'000'000'000;
  enum class Verdict : uint8_t { kAccept, kOutOfOrder, kRestart };
  Verdict Check(int64_t stamp_ns) {
    Verdict v = Verdict::kAccept;
    if (any_ && stamp_ns <= last_) {
      if (last_ - stamp_ns <= kRestartNs) return Verdict::kOutOfOrder;
      v = Verdict::kRestart;
    }
    any_ = true, last_ = stamp_ns;
    return v;
  }

 private:
  bool any_ = false;
  int64_t last_ = 0;
};

}  // namespace v2v::runtime
