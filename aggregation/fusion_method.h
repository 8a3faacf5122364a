// The one implementation of every fusion method (method.h): what a vehicle publishes as a
// sender, and how a receiving vehicle fuses what its window hands it. The offline
// evaluation (`v2v eval`, the studies), the vehicle node (vehicle/vehicle_pipeline.h) and
// the offline reference of `--verify` all run these, on the runtime's own message structs,
// so Table 1, the fleet and the check compute the same thing by construction.
//
//   MethodModels  the loaded networks and codecs (read-only once loaded; share one set)
//   Perception    one vehicle at one sweep: its sweeps, its BEV, z of each backbone once;
//                 Publish(kind) is the message it sends as a sender of `kind`
//   Receiver      one receiving vehicle of one method: Fuse(self, window frames) -> its
//                 published detections; keeps LiDAR senders' earlier sweeps
//
// Receiving, for every method: LiDAR senders' sweeps join the receiver's BEV (LiDAR
// Fusion's detector, or V2VNet's backbone for a mixed receiver), feature senders go
// through V2VNet with their Δt and relative pose, output senders' boxes are merged last
// (Output Fusion). An input the method cannot fuse, that does not decode or has the wrong
// shape is dropped and counted by reason. Every vehicle leaves its own footprint out of
// what it publishes (perception/own_footprint.h). Torch-free header.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "aggregation/method.h"
#include "aggregation/vehicle_sweeps.h"
#include "core/inference_precision.h"
#include "core/rotated_box.h"
#include "core/status.h"
#include "perception/bev_grid.h"
#include "perception/metrics.h"
#include "runtime/node/sweep_processor.h"

namespace v2v::perception {
class Int8Observer;  // perception/int8_head.h
}  // namespace v2v::perception

namespace v2v::aggregation {

// Thread CPU milliseconds per stage of a vehicle's sweeps (cumulative). kSense is the
// caller's (the sensor); the others are charged here.
enum class Stage : uint8_t { kSense, kVoxelize, kBackbone, kEncode, kDecode, kAggregate, kHead, kCount };
inline constexpr const char* kStageNames[] = {"sense", "voxelize", "backbone", "encode", "decode", "aggregate", "head"};
struct StageTimes {
  double ms[static_cast<int>(Stage::kCount)] = {};
  uint64_t runs[static_cast<int>(Stage::kCount)] = {};  // how often each stage ran
};
// Charges the calling thread's CPU time from construction to destruction to a stage.
class StageTimer {
 public:
  StageTimer(StageTimes* times, Stage s);
  ~StageTimer();
  StageTimer(const StageTimer&) = delete;
  StageTimer& operator=(const StageTimer&) = delete;

 private:
  StageTimes* times_;
  Stage stage_;
  double t0_;
};

class MethodModels {
 public:
  // Loads what vehicles of `methods` need (the single-vehicle network always; LiDAR Fusion's
  // detector, V2VNet, the learned codec when a method uses them). A missing file, or one that
  // does not match the grid or the z channels, is a clear error.
  static StatusOr<std::shared_ptr<MethodModels>> Load(const MethodOptions& options, const perception::BevGrid& grid,
                                                      const std::vector<Method>& methods);
  ~MethodModels();
  const MethodOptions& options() const;
  const perception::BevGrid& grid() const;
  // The loaded V2VNet's graph, e.g. "star around the receiver, 2 rounds" or "full graph, 2
  // rounds" (the paper's); empty without a V2VNet model. Reports name the graph they ran.
  std::string V2VNetGraph() const;
  // The dense convs' inference precision (MethodOptions::precision, resolved at Load);
  // benchmarks switch it to time both paths in one process.
  Precision precision() const;
  // kInt8 needs Load at --precision int8 (it loads the calibrations); otherwise the heads stay float.
  void SetPrecision(Precision p);
  // Calibration (`v2v eval --calibrate-int8`): the output network `method`'s receiver runs
  // records its activation ranges into `observer` (null: none does).
  void ObserveHeads(const std::shared_ptr<perception::Int8Observer>& observer, Method method);
  // The weights file holding that output network.
  std::string HeadWeights(Method method) const;

  struct Impl;
  Impl& impl() { return *impl_; }

 private:
  MethodModels() = default;
  std::unique_ptr<Impl> impl_;
};

class Perception {
 public:
  // `own`: the vehicle's sweeps at this sweep start; `footprint`: its own box in its frame.
  Perception(std::shared_ptr<MethodModels> models, VehicleSweeps own, const RotatedBox& footprint,
             StageTimes* times = nullptr);
  ~Perception();
  Perception(Perception&&) noexcept;
  Perception& operator=(Perception&&) noexcept;

  const VehicleSweeps& sweeps() const;
  const RotatedBox& footprint() const;
  // The message this vehicle publishes as a sender of `kind` (resolve mixed with SendKind
  // first): nothing, a DetectionFrame, a LidarFrame or a FeatureFrame, headers unset.
  StatusOr<runtime::OutgoingMessage> Publish(Method kind);
  // Computes now the z a receiver of `method` detects on when nothing is fused, so that a
  // timed Fuse() measures fusion, not the vehicle's own backbone.
  void Prepare(Method method);

  struct Impl;
  Impl& impl() { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

class Receiver {
 public:
  // `sweep_period_ns`: the senders' sweep period (a LiDAR sender's earlier sweeps are its
  // earlier messages, one period apart).
  Receiver(Method method, std::shared_ptr<MethodModels> models, int64_t sweep_period_ns, StageTimes* times = nullptr);
  ~Receiver();
  Receiver(Receiver&&) noexcept;

  Method method() const;
  // This vehicle's detections from its own perception and the window's frames.
  StatusOr<std::vector<perception::ScoredDetection>> Fuse(Perception& self, const std::vector<runtime::FusedFrame>& inputs);
  // A LiDAR sender's message heard before (an earlier sweep of its sender), kept for the BEV
  // of later sweeps without being fused now: how the offline evaluation, which scores
  // isolated frames, gives a receiver what a running one has already received.
  void Remember(const runtime::FusedFrame& lidar);
  // A feature message this receiver could never fuse, before it is queued: kBadShape if its
  // shape is not this receiver's z, kTooLarge if its bitstream is longer than the codec can
  // produce for that shape (compression::FeatureCodec::MaxBytes); kNone otherwise.
  runtime::RejectReason Admit(const runtime::AnyMessage& m) const;
  const std::map<std::string, uint64_t>& rejections() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// A LiDAR Fusion message of one sweep (points in the sender's frame), Draco-coded.
StatusOr<runtime::LidarFrame> LidarMessage(const std::vector<perception::BevPoint>& points, int draco_bits);

// Every earlier sweep of a LiDAR sender `s` as the message it sent one period apart before
// this one, remembered by `rx`: what a running receiver has already heard, for offline
// callers that score or time isolated frames.
Status RememberEarlierSweeps(Receiver& rx, const VehicleSweeps& s, int64_t period_ns, int draco_bits);

// The message as the transport carries it, with the sender's header (false for nothing).
bool ToAnyMessage(runtime::OutgoingMessage&& m, const runtime::FrameHeader& header, runtime::AnyMessage* out);

// The header a vehicle's node writes on what it sends for sweep `frame`: its id, the sweep
// start and its own (odometry) pose.
runtime::FrameHeader NodeHeader(const VehicleSweeps& sender, int frame);

// For the programs that stand in for the transport (evaluation, the offline reference, the
// bench, the warm-up): the fusion window's frame of a message stamped with `header` (held in
// *stamped) — delta_t_ns old, the sender placed at `localised` (where the receiver believes
// it is; default its reported pose) relative to receiver_pose.
runtime::FusedFrame InWindow(const runtime::FrameHeader& header, const runtime::AnyMessage* stamped, const Se2& receiver_pose,
                             int64_t delta_t_ns = 0, const std::optional<runtime::Pose6>& localised = std::nullopt);
// ToAnyMessage into *slot, then InWindow; nothing when the method sent nothing.
std::optional<runtime::FusedFrame> AsReceived(runtime::OutgoingMessage&& m, const runtime::FrameHeader& header,
                                              const Se2& receiver_pose, runtime::AnyMessage* slot, int64_t delta_t_ns = 0,
                                              const std::optional<runtime::Pose6>& localised = std::nullopt);

// Bytes of a message's payload as `v2v eval` reports them: the bitstream, the Draco
// payload, or kDetectionHeaderBytes + kDetectionBytes per detection; 0 for none.
double MessageBytes(const runtime::OutgoingMessage& m);

}  // namespace v2v::aggregation
