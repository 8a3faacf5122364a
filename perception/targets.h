// Training targets and decoding for the anchor-free detection + forecast head, on the
// output grid (BevGrid::OutRows x OutCols, 2 m cells by default). Torch-free.
//
// Per cell: a classification target (1 inside a ground-truth box; a small object that
// covers no cell centre claims the cell nearest its centre) and, for positive cells, 6 box
// values (dx, dy: centre offset from the cell centre in cells; log length, log width;
// sin and cos of heading) and 12 forecast values ((waypoint - centre) / kWaypointScale).
#pragma once

#include <optional>
#include <vector>

#include "core/rotated_box.h"
#include "core/trajectory.h"
#include "perception/bev_grid.h"
#include "perception/metrics.h"

namespace v2v::perception {

constexpr int kBoxValues = 6;
constexpr int kForecastValues = 2 * kNumWaypoints;
constexpr double kWaypointScale = 10.0;

struct CellTargets {
  std::vector<float> cls;       // OutRows * OutCols
  std::vector<float> box;       // kBoxValues planes
  std::vector<float> forecast;  // kForecastValues planes
  int positives = 0;
};

CellTargets MakeTargets(const BevGrid& grid, const std::vector<GroundTruthObject>& objects);

struct DecodeOptions {
  double score_threshold = 0.1;
  int max_detections = 200;
  double nms_iou = 0.1;  // vehicles do not overlap: suppress any real overlap
  // Box voting: each kept detection's box and forecast become the score-weighted mean of
  // every candidate cell's that overlaps it by IoU >= vote_iou with a heading within 90°
  // (its score stays the highest one). Several cells regress each object; their mean
  // localises it more tightly than the best-scored cell alone. 0 turns it off. 0.4 was
  // chosen on the val split (docs/bench/box_voting_val.json: AP@0.7 +2.7 No Fusion, +2.3
  // Output Fusion, +3.4 V2VNet over plain NMS).
  double vote_iou = 0.4;
  // The receiver's own box (own_footprint.h): candidates on it are no detection and never
  // vote, so the vehicle itself can neither be reported nor suppress a neighbour in NMS.
  std::optional<RotatedBox> own_footprint;
};

// NMS test shared by every decoder and merger: whether d overlaps (IoU > iou, centres within
// 20 m) any box already kept.
bool SuppressedBy(const std::vector<ScoredDetection>& kept, const ScoredDetection& d, double iou);

// Inverts MakeTargets on network outputs (score = sigmoid(logit) already applied), then
// drops candidates on the receiver's own footprint, then rotated-box NMS and box voting.
// Planes as in CellTargets.
std::vector<ScoredDetection> Decode(const BevGrid& grid, const float* scores, const float* box, const float* forecast,
                                    const DecodeOptions& options = DecodeOptions());

}  // namespace v2v::perception
