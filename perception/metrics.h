// Detection and forecasting metrics, exactly as DESIGN.md defines them, so every tool
// (v2v eval, v2v score, the fleet's online scorer) agrees:
//
//  AP at an IoU threshold: rotated-box BEV IoU; the detections of all frames are sorted
//  globally by score (per-frame sorting inflates AP, see OpenCOOD #101) and matched
//  greedily in that order to the unmatched ground-truth box of highest IoU in their frame,
//  each ground-truth box once; AP is the area under the all-point interpolated precision
//  envelope (VOC 2010): sum over recall steps of (r_i - r_{i-1}) * max_{r' >= r_i} p(r').
//
//  Operating point: the score threshold at which recall first reaches 0.9 (or the highest
//  recall reached). There:
//   - l2 at 1, 2, 3 s: mean centre displacement of forecast waypoints 1, 3, 5 (0-based)
//     against the matched ground truth, over true positives at IoU 0.5;
//   - TCR(tau): the percentage of detections whose forecast box at some waypoint overlaps
//     another detection's forecast box at the same waypoint with IoU > tau (tau = 0.01).
//     A forecast box keeps the detection's size, sits at the waypoint, and points along
//     the motion between waypoints (the current heading while nearly stationary).
//
// Callers filter the region and drop SDVs before scoring; frames without ground truth or
// detections are fine.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "core/rotated_box.h"
#include "core/status.h"
#include "core/trajectory.h"

namespace v2v::perception {

struct ScoredDetection {
  RotatedBox box;
  double score = 0.0;
  Trajectory forecast;
};

struct GroundTruthObject {
  RotatedBox box;
  Trajectory forecast;
};

struct EvalFrame {
  std::string id;
  std::vector<GroundTruthObject> ground_truth;
  std::vector<ScoredDetection> detections;
};

struct PrCurve {
  std::vector<double> recall, precision, score;  // one point per detection, score order
};

struct ApResult {
  double ap = 0.0;  // in [0, 1]
  int num_ground_truth = 0;
  int num_detections = 0;
  PrCurve curve;
};

ApResult AveragePrecision(const std::vector<EvalFrame>& frames, double iou_threshold);

// The pieces every AP and operating point is built from (also the paired bootstrap's):
// - one frame's greedy matching in its score order (ties by index): match[d] = ground-truth
//   index of detection d, or -1; the global-order matching is this per frame;
// - AP of detections already in global score order, given whether each is a true positive
//   (fills `curve`'s recall and precision when given);
// - the operating point: how many of them reach `recall_target` (or the highest recall).
std::vector<int> MatchInFrame(const EvalFrame& frame, double iou_threshold);
double ApFromRanked(const std::vector<bool>& true_positive, int num_ground_truth, PrCurve* curve = nullptr);
size_t OperatingPoint(const std::vector<bool>& true_positive, int num_ground_truth, double recall_target);

struct ForecastResult {
  double score_threshold = 0.0;
  double recall = 0.0;           // recall reached at the operating point (IoU 0.5)
  int true_positives = 0;
  double l2_1s = 0.0, l2_2s = 0.0, l2_3s = 0.0;  // metres
  double tcr_percent = 0.0;
  int detections_at_operating_point = 0;
};

ForecastResult EvaluateForecast(const std::vector<EvalFrame>& frames, double recall_target = 0.9,
                                double tcr_tau = 0.01);

// The box a forecast implies at waypoint i (0-based).
RotatedBox ForecastBox(const RotatedBox& box, const Trajectory& forecast, int i);

struct Metrics {
  ApResult ap50, ap70;
  ForecastResult forecast;
};
Metrics Evaluate(const std::vector<EvalFrame>& frames);

// A frame where some boxes are present but not scored (other SDVs, objects outside a
// bucket): a detection whose best match is an ignored box (IoU > 0.1 and at least its best
// IoU with a scored one) is dropped rather than counted as a false positive.
EvalFrame MakeEvalFrame(std::string id, std::vector<GroundTruthObject> scored, const std::vector<RotatedBox>& ignored,
                        const std::vector<ScoredDetection>& detections);

// JSON I/O of the scoring format (docs/metrics.md): ground truth and detections in two
// files keyed by frame id. kInvalidArgument / kDataLoss with the offending path on bad input.
StatusOr<std::vector<EvalFrame>> LoadScoringFiles(const std::string& gt_path, const std::string& det_path);
// Writes `frames` in that format (atomically; LoadScoringFiles reads back the same metrics).
// An empty gt_path writes only the detections.
Status WriteScoringFiles(const std::vector<EvalFrame>& frames, const std::string& gt_path, const std::string& det_path);
// Several methods' scored frames of the same ground truth as DIR/gt.json (from the first
// method's frames) and DIR/METHOD_det.json each (`v2v eval --dump-scoring`); DIR is created.
Status WriteScoringDump(const std::string& dir, const std::vector<std::pair<std::string, const std::vector<EvalFrame>*>>& methods);
// The frames without the detections scoring below min_score (scoring at a fixed threshold).
std::vector<EvalFrame> DropBelowScore(std::vector<EvalFrame> frames, double min_score);
// The one metrics JSON schema (docs/metrics.md), used by `v2v eval`, `v2v score`, the fleet
// report and the studies: {"ap50", "ap70" (percent), "num_ground_truth", "num_detections",
// "l2_1s", "l2_2s", "l2_3s" (m), "tcr_percent", "operating_point": {"score_threshold",
// "recall", "detections", "true_positives"}} and, with pr_curves, "pr_curve_iou50" /
// "pr_curve_iou70": {"recall", "precision", "points_of"} at plot resolution.
std::string MetricsToJson(const Metrics& m, bool pr_curves = true);
std::string MetricsTable(const Metrics& m);

}  // namespace v2v::perception
