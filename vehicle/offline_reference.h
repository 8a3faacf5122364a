// OfflineReference: what `v2v eval` computes offline for a fleet's vehicles and frames,
// for the consistency check of the distributed path (`v2v fleet --verify`): every vehicle's
// sweeps from the offline examples (aggregation::BuildFusionExample), its message and its
// fusion from the one implementation of the method (aggregation/fusion_method.h), and an
// ideal in-process delivery — every message to every other vehicle at Δt = 0, in sender id
// order, with the header a node writes. A fleet run with the ideal link and zero trigger
// offsets must reproduce it: the same bitstream per vehicle and frame (CRC-32C) and the
// same detections within float tolerance; what it checks is the distributed part (DDS,
// window, link model, clocks, the node's sensing).
//
// Every method of aggregation/method.h is supported. Requires every SDV to start its sweeps
// at the frame time (config sim.max_trigger_offset_s = 0): with offsets the window pairs a
// receiver with its senders' previous sweeps, which the offline path does not model.
// Torch-free header.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "core/status.h"
#include "perception/bev_grid.h"
#include "perception/metrics.h"
#include "runtime/messages.h"
#include "sim/scene.h"
#include "vehicle/fleet_scorer.h"
#include "vehicle/vehicle_pipeline.h"

namespace v2v::vehicle {

struct ReferenceFrame {
  uint32_t crc32c = 0;   // of the bitstream the vehicle sends (0 when it sends nothing)
  size_t bytes = 0;
  std::vector<perception::ScoredDetection> detections;  // its fused output
};

StatusOr<std::map<FrameKey, ReferenceFrame>> OfflineReference(const PipelineOptions& options, const sim::Scene& scene,
                                                              const perception::BevGrid& grid,
                                                              const std::vector<uint32_t>& sdvs, int first_frame,
                                                              int num_frames);

struct ConsistencyReport {
  int frames_compared = 0;
  int frames_missing = 0;       // in the reference but not received from the fleet
  int bitstream_mismatches = 0; // CRC or size differs
  int count_mismatches = 0;     // different number of detections
  double max_position_error_m = 0, max_score_error = 0;
  bool ok() const { return frames_compared > 0 && frames_missing == 0 && bitstream_mismatches == 0 && count_mismatches == 0 &&
                           max_position_error_m <= 1e-3 && max_score_error <= 1e-4; }
};

// `sent` gives each (vehicle, frame)'s CRC-32C and size as the node logged them.
ConsistencyReport CompareWithReference(const std::map<FrameKey, ReferenceFrame>& reference,
                                       const std::map<FrameKey, runtime::DetectionFrame>& fleet,
                                       const std::map<FrameKey, std::pair<uint32_t, size_t>>& sent);

}  // namespace v2v::vehicle
