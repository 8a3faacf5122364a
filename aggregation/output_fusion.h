// Output Fusion, the late-fusion baseline: each sender's post-NMS boxes and forecasts are
// moved into the receiver's frame by the relative pose, advanced by the message delay along
// their own forecast (piecewise-linear velocity model: the centre follows the straight
// segments between waypoints), merged with the receiver's detections, and NMS'd again.
// Torch-free.
#pragma once

#include <optional>
#include <vector>

#include "core/se2.h"
#include "perception/metrics.h"

namespace v2v::aggregation {

struct SenderDetections {
  std::vector<perception::ScoredDetection> detections;  // in the sender's frame
  Se2 T_k_i;                                            // sender frame in the receiver's frame
  double dt_s = 0;                                      // receiver sweep start - sender sweep start
};

// The lowest score an Output Fusion sender puts on the wire, by default: chosen on val
// (docs/bench/output_threshold_val.json: the highest AP@0.7 of 0.1 ... 0.7, 1.8 KB a
// message instead of 9.3 KB at 0.1, the decoder's own candidate threshold, which sends
// every box).
inline constexpr double kOutputSendMinScore = 0.4;

// What an Output Fusion sender publishes: its detections scoring at least min_score (the
// boxes themselves as decoded; the threshold only leaves boxes out). Every sender of
// `v2v eval` and of the fleet goes through here.
std::vector<perception::ScoredDetection> OutputMessage(std::vector<perception::ScoredDetection> detections, double min_score);

struct OutputFusionOptions {
  double nms_iou = 0.1;               // as the single-vehicle decoder
  double x_half = 100.0, y_half = 40.0;  // the receiver's output region
  // The receiver's own box: every detection on it (own_footprint.h) is dropped before NMS.
  std::optional<RotatedBox> own_footprint;
};

// Detection (box + forecast) expressed in another frame.
perception::ScoredDetection TransformDetection(const perception::ScoredDetection& d, const Se2& T_k_i);

// The detection dt_s later: centre moved along the forecast polyline (0 -> waypoint 1 ->
// ...), forecast re-based to start there (extrapolated past 3 s with the last segment),
// heading turned to the direction of travel when it moves. dt_s in [0, 0.5].
perception::ScoredDetection AdvanceAlongForecast(const perception::ScoredDetection& d, double dt_s);

// Merges own and senders' detections (senders with non-finite pose or delay are skipped and
// counted in *skipped), keeps those in the output region and off the receiver's own
// footprint, NMS by score.
std::vector<perception::ScoredDetection> FuseOutputs(const std::vector<perception::ScoredDetection>& own,
                                                     const std::vector<SenderDetections>& senders,
                                                     const OutputFusionOptions& options = OutputFusionOptions(),
                                                     int* skipped = nullptr);

}  // namespace v2v::aggregation
