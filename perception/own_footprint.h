// The receiver's own footprint. A vehicle knows its own box, so a detection on it is the
// vehicle itself — a sender's box of it moved into its frame, a merged cloud's points on
// its roof — never an object to report. Every receiver (offline evaluation, the fleet
// node, the offline reference) drops such detections before NMS and before it publishes,
// and every scorer puts the receiver's box in the ignore set (shared/DESIGN.md, "Evaluation
// region"): the same rule for every method. Torch-free.
#pragma once

#include <vector>

#include "core/rotated_box.h"
#include "perception/metrics.h"

namespace v2v::perception {

// Overlap above which a box is taken for the receiver itself: the scorers' ignore overlap.
// Vehicles do not overlap, so a real neighbour never reaches it.
inline constexpr double kOwnFootprintIou = 0.1;

// Whether `box` (receiver frame) lies on `own`: IoU > kOwnFootprintIou or its centre inside.
bool OnOwnFootprint(const RotatedBox& own, const RotatedBox& box);

// `dets` without those on `own`; order kept.
std::vector<ScoredDetection> DropOnOwnFootprint(std::vector<ScoredDetection> dets, const RotatedBox& own);

}  // namespace v2v::perception
