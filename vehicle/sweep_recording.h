// A sweep recording on disk: one vehicle's own sweeps, each a PCD file (sim/pcd_export.h:
// binary x y z intensity t hit, which PCL and ROS tools open), listed in an index `sweeps.txt`
// that a program in any language reads line by line:
//   v2v-sweeps 1
//   period_ns 100000000                 the sweep period
//   footprint LENGTH WIDTH              the vehicle's own box, centred on its frame (metres)
//   schedule_from FRAME                 earlier sweeps are history for the first ones only
//   sweep FRAME START_NS X Y HEADING FILE
// one `sweep` line per sweep in increasing frame and start order: its index, its start (ns on
// the recording's clock), the vehicle's world pose at the start (%.17g: exact doubles) and its
// PCD file, relative to the index. Points are in the vehicle's frame at the sweep's start.
//
// `v2v sim record-sweeps` writes one from V2V-Sim; `v2v node --sensor recording` replays it; a
// DDS program can publish it as a LiDAR driver and a localiser would (tests/dds_stack/).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "core/rotated_box.h"
#include "core/status.h"
#include "runtime/node/sensor_source.h"
#include "sim/scene.h"

namespace v2v::vehicle {

struct SweepRecording {
  int64_t period_ns = 0;
  double length = 0, width = 0;  // the footprint
  int schedule_from = 0;
  std::vector<std::pair<int, runtime::SensorSweep>> sweeps;  // (frame, sweep)

  RotatedBox Footprint() const { return RotatedBox{Eigen::Vector2d::Zero(), length, width, 0.0}; }
};

// Writes `dir` (created; must not hold an index already).
Status WriteSweepRecording(const std::string& dir, const SweepRecording& r);
// Reads and checks a recording: a malformed index, a missing or unreadable PCD file, frames or
// starts out of order, a non-finite pose are errors naming the file and line.
StatusOr<SweepRecording> ReadSweepRecording(const std::string& dir);

// Sweeps [first_frame - past, first_frame + num_frames) of actor `actor`, as its node senses them
// (vehicle/sim_sensor_source.h); schedule_from = first_frame.
// `progress(done, total)` after each sweep, if given.
StatusOr<SweepRecording> RecordSimSweeps(const sim::Scene& scene, int actor, int first_frame, int num_frames, int past,
                                         int threads, const std::function<void(int, int)>& progress = nullptr);

// A node's sensor replaying `r`: the sweeps from schedule_from on are its schedule; the earlier
// ones are their history.
std::unique_ptr<runtime::RecordedSensorSource> ReplaySource(SweepRecording r);

}  // namespace v2v::vehicle
