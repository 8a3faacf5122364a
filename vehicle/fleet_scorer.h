// FleetScorer: the fleet's online scorer. A plain DDS participant (as any vehicle stack
// would join) that subscribes to every vehicle's fused DetectionFrames while the fleet runs,
// validates them like a node does (bad samples are counted and dropped), and at the end
// scores each vehicle's frames against V2V-Sim ground truth with the metrics of `v2v eval`
// (AP@0.5/0.7 with rotated IoU over all frames, ℓ2 at 1/2/3 s, TCR; other SDVs excluded,
// objects with 0 points included). Torch-free.
#pragma once

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "core/status.h"
#include "perception/metrics.h"
#include "perception/paired_bootstrap.h"
#include "runtime/messages.h"
#include "runtime/transport/transport.h"
#include "runtime/validation.h"
#include "sim/scene.h"

namespace v2v::vehicle {

struct ScorerOptions {
  runtime::Vendor vendor = runtime::Vendor::kCyclone;
  runtime::TransportOptions transport;  // with security: the observer identity
  std::string topic_suffix;
  std::vector<uint32_t> fleet;  // known senders
};

using FrameKey = std::pair<uint32_t, uint64_t>;  // (vehicle, frame)

class FleetScorer {
 public:
  static StatusOr<std::unique_ptr<FleetScorer>> Create(const ScorerOptions& options);
  ~FleetScorer();
  // Stops listening (after taking what is queued); idempotent.
  void Stop();
  // Valid frames received, by (vehicle, frame); the first of any repeats.
  std::map<FrameKey, runtime::DetectionFrame> Frames() const;
  runtime::RejectCounters Rejected() const;

 private:
  FleetScorer() = default;
  void Loop();
  ScorerOptions o_;
  std::unique_ptr<runtime::Transport> transport_;
  std::unique_ptr<runtime::Reader> reader_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
  mutable std::mutex mu_;
  std::map<FrameKey, runtime::DetectionFrame> frames_;
  runtime::RejectCounters rejected_;
};

struct FleetScore {
  std::vector<perception::EvalFrame> frames;  // every scored (vehicle, frame), id "vehicle/frame"
  perception::Metrics all;
  std::map<uint32_t, perception::Metrics> per_vehicle;
  int frames_scored = 0;
  int frames_missing = 0;  // (vehicle, frame) pairs the scorer never received
};

// Ground truth of each vehicle's region at each of its frames (LabelFrame at its sweep
// start; the fleet's SDVs flagged and not scored). Frames never received (a killed
// vehicle's, or lost) are counted missing, not scored.
FleetScore ScoreFleet(const sim::Scene& scene, const std::vector<uint32_t>& sdvs, int first_frame, int num_frames,
                      const std::map<FrameKey, runtime::DetectionFrame>& frames);

// Two runs of the same scenario (`run` against `reference`, e.g. attacked and clean), paired
// over the (vehicle, frame)s both scored: run - reference with 95 % bootstrap intervals
// (perception/paired_bootstrap.h). kInvalidArgument when they share no frame.
StatusOr<std::vector<perception::PairedDifference>> PairedFleetDifferences(const FleetScore& run, const FleetScore& reference,
                                                                            const perception::BootstrapOptions& options,
                                                                            int* common_frames = nullptr);

}  // namespace v2v::vehicle
