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
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "core/rotated_box.h"
#include "core/setting.h"
#include "core/status.h"
#include "runtime/node/sensor_source.h"
#include "sim/scene.h"
#include "sim/sim_config.h"

namespace v2v::vehicle {

struct SweepRecording {
  int64_t period_ns = 0;
  double length = 0, width = 0;  // the footprint
  int schedule_from = 0;
  std::vector<std::pair<int, runtime::SensorSweep>> sweeps;  // (frame, sweep)

  RotatedBox Footprint() const { return RotatedBox{Eigen::Vector2d::Zero(), length, width, 0.0}; }
};

// Writes a recording sweep by sweep: each Add() writes its PCD file and rewrites the index
// (atomically, lines in frame order), so a run stopped at any moment leaves a readable recording.
class SweepRecordingWriter {
 public:
  // `dir` is created; it must not hold a recording already.
  static StatusOr<std::unique_ptr<SweepRecordingWriter>> Create(const std::string& dir, int64_t period_ns, double length,
                                                                double width);
  // `scheduled`: a sweep of the node's schedule (else history only, before schedule_from).
  Status Add(int frame, const runtime::SensorSweep& sweep, bool scheduled);
  size_t sweeps() const { return lines_.size(); }

 private:
  SweepRecordingWriter() = default;
  std::string dir_;
  int64_t period_ns_ = 0;
  double length_ = 0, width_ = 0;
  int schedule_from_ = 0;
  bool any_scheduled_ = false;
  std::map<int, std::string> lines_;  // by frame
};

// Writes `r` into `dir` (created; must not hold a recording already).
Status WriteSweepRecording(const std::string& dir, const SweepRecording& r);
// Reads and checks a recording: a malformed index, a missing or unreadable PCD file, frames or
// starts out of order, a non-finite pose are errors naming the file and line.
StatusOr<SweepRecording> ReadSweepRecording(const std::string& dir);

// Sweeps [first_frame - past, first_frame + num_frames) of actor `actor`, as its node senses them
// (vehicle/sim_sensor_source.h); schedule_from = first_frame.
// `progress(done, total)` after each sweep, if given.
StatusOr<SweepRecording> RecordSimSweeps(const sim::Scene& scene, int actor, int first_frame, int num_frames, int past,
                                         int threads, const std::function<void(int, int)>& progress = nullptr);

// `v2v sim record-sweeps`: one SDV's sweeps of a scenario, written as a recording.
struct SimSweepRecordingRequest {
  uint64_t seed = 300000;
  int id = -1;  // the vehicle's actor id
  int first_frame = 4;
  int frames = 50;
  int past = 4;
  bool sync_triggers = false;  // every SDV sweeps at the frame time (as `v2v fleet --sync-triggers`)
  int threads = 2;
  std::string out;
};
std::vector<Setting> SimSweepRecordingSettings(SimSweepRecordingRequest& r);
// Generates the scenario of `config`, records the sweeps and writes them to `r.out`.
StatusOr<SweepRecording> RecordSimSweepsTo(sim::SimConfig config, const SimSweepRecordingRequest& r,
                                           const std::function<void(int, int)>& progress = nullptr);

// A node's sensor replaying `r`: the sweeps from schedule_from on are its schedule; the earlier
// ones are their history.
std::unique_ptr<runtime::RecordedSensorSource> ReplaySource(SweepRecording r);

// A sensor that records what it gives the node (`v2v node --record-sweeps DIR`): every call goes to
// `inner`; each sweep the node reads is also added to a recording in `dir`, framed by the
// inner schedule (a sweep read only as history gets the frame its start implies). A write
// error stops the recording — counted in Rejections() as record_failed — never the node.
class RecordingSensorSource final : public runtime::SensorSource {
 public:
  static StatusOr<std::unique_ptr<RecordingSensorSource>> Create(runtime::SensorSource& inner, const std::string& dir);

  int64_t SweepPeriodNs() const override { return inner_->SweepPeriodNs(); }
  const std::vector<runtime::SweepSlot>& Schedule() const override { return inner_->Schedule(); }
  Se2 EgoPose(int64_t t_ns) const override { return inner_->EgoPose(t_ns); }
  StatusOr<runtime::SensorSweep> Sweep(int64_t start_ns) override;
  RotatedBox EgoFootprint() const override { return inner_->EgoFootprint(); }
  bool IsLive() const override { return inner_->IsLive(); }
  StatusOr<std::vector<runtime::SweepSlot>> Poll() override { return inner_->Poll(); }
  std::vector<std::pair<std::string, uint64_t>> Rejections() const override;
  const Status& record_status() const { return status_; }

 private:
  RecordingSensorSource() = default;
  runtime::SensorSource* inner_ = nullptr;
  std::unique_ptr<SweepRecordingWriter> writer_;
  Status status_;
};

}  // namespace v2v::vehicle
