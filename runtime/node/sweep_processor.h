// SweepProcessor: what a vehicle node does with its own sweeps and with what it receives —
// the seam between the runtime (DDS, link model, window; bytes only, never tensors) and the
// vehicle's perception stack (vehicle/vehicle_pipeline.h), or a synthetic stand-in for
// transport tests.
//
// Per sweep the node calls Produce() at sweep end and publishes what it returns (nothing for
// No Fusion; a FeatureFrame for V2VNet; a LidarFrame for LiDAR Fusion; a DetectionFrame with
// the vehicle's own detections, on the shared-outputs topic, for Output Fusion). The node
// fills every header field (sender, seq, sweep start, pose) and the CRC. At the sweep's
// deadline it calls Fuse() with the window's frames, already validated, and publishes the
// returned DetectionFrame on the detections topic. Fuse() must not fail on one bad input:
// it drops and counts it (Rejections()) and fuses the rest.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "core/status.h"
#include "runtime/messages.h"
#include "runtime/node/sensor_source.h"
#include "runtime/validation.h"

namespace v2v::runtime {

// Topic of the DetectionFrames that Output Fusion vehicles share (their own, pre-fusion
// detections); the fused results go to DefaultTopicName(kDetectionFrame).
inline constexpr const char* kSharedOutputsTopic = "v2v_shared_outputs";

using OutgoingMessage = std::variant<std::monostate, FeatureFrame, LidarFrame, DetectionFrame>;

// One frame of the fusion window, as the processor gets it.
struct FusedFrame {
  uint32_t sender = 0;
  int64_t delta_t_ns = 0;       // receiver sweep start - sender sweep start (>= 0)
  Pose6 sender_pose;            // as the sender reported it (world frame)
  Pose6 relative_pose;          // sender frame in the receiver's frame: T_receiver^-1 * T_sender
  const AnyMessage* message = nullptr;  // FeatureFrame, LidarFrame or DetectionFrame
};

class SweepProcessor {
 public:
  virtual ~SweepProcessor() = default;
  // At the end of sweep `frame` (started at sweep_start_ns, sim time): what to send.
  virtual StatusOr<OutgoingMessage> Produce(int frame, int64_t sweep_start_ns) = 0;
  // At the deadline of sweep `frame`: this vehicle's detections from the window's frames.
  virtual StatusOr<DetectionFrame> Fuse(int frame, int64_t sweep_start_ns, const std::vector<FusedFrame>& inputs) = 0;
  // Whether a received message that passed format validation is one this vehicle could fuse
  // at all (its codec's size bound for the shape, the shape of its own features): checked
  // before the link model, so a message it can never use takes no airtime or window slot.
  virtual RejectReason Admit(const AnyMessage&) const { return RejectReason::kNone; }
  // Thread CPU milliseconds spent so far per named stage (reported in the node summary).
  virtual std::vector<std::pair<std::string, double>> StageCpuMs() const { return {}; }
  // Inputs dropped inside Fuse() so far, per reason (reported in the node summary).
  virtual std::vector<std::pair<std::string, uint64_t>> Rejections() const { return {}; }
  // The points this vehicle sensed for the sweep starting at sweep_start_ns (its frame), while
  // the processor still holds them (at least until that sweep's Fuse() returns); empty if it
  // keeps none. For recordings.
  virtual std::vector<SensorPoint> SensedPoints(int64_t /*sweep_start_ns*/) const { return {}; }
};

// Transport tests: a FeatureFrame of deterministic incompressible bytes of the given size
// (entropy-coded features look like this on the wire); fuses nothing.
class SyntheticProcessor final : public SweepProcessor {
 public:
  explicit SyntheticProcessor(size_t bytes) : bytes_(bytes) {}
  StatusOr<OutgoingMessage> Produce(int frame, int64_t sweep_start_ns) override;
  StatusOr<DetectionFrame> Fuse(int, int64_t, const std::vector<FusedFrame>&) override { return DetectionFrame{}; }
  void set_sender(uint32_t id) { sender_ = id; }

 private:
  size_t bytes_;
  uint32_t sender_ = 0;
};

}  // namespace v2v::runtime
