// The paper's studies as plans of offline evaluations (fusion_eval.h) and the reports they
// make: Table 1, visibility and the mixed fleet (one evaluation each), delay, pose noise
// and SDV density (one evaluation per level, AP@0.7 per method against the level) and
// compression (accuracy against bytes per message). `v2v eval --study` runs them; the
// evaluation itself is injected, so a plan and its report are tested without models.
#pragma once

#include <array>
#include <functional>
#include <string>
#include <vector>

#include "aggregation/train/fusion_eval.h"
#include "core/status.h"

namespace v2v::aggregation {

inline constexpr std::array<const char*, 7> kStudies{"table1", "delay", "pose-noise", "density", "compression", "visibility", "mixed"};

struct StudyRun {
  std::string label;  // for progress lines: "delay 0.05"
  double x = 0;       // the level (sweeps; compression: Draco bits)
  FusionEvalOptions options;
};

struct StudyPlan {
  std::string study;
  std::string x_label;  // sweeps: the level's axis
  std::vector<StudyRun> runs;
};

// The evaluations `study` (one of kStudies) runs, each `base` with the study's methods and
// level applied. InvalidArgument for an unknown study.
StatusOr<StudyPlan> PlanStudy(const std::string& study, const FusionEvalOptions& base);

using StudyEvaluator = std::function<StatusOr<FusionEvalResult>(const StudyRun&)>;

// Evaluates the plan's runs in order and writes DIR/STUDY.json (every run's FusionEvalToJson),
// DIR/STUDY.md (the study's table) and DIR/STUDY.png (PR curves, AP@0.7 against the level,
// or accuracy against bytes). Returns the markdown. The first failing evaluation's status
// is returned and nothing is written.
StatusOr<std::string> RunStudy(const StudyPlan& plan, const StudyEvaluator& evaluate, const std::string& dir);

// Where one evaluation's results go besides the console ("" = not written).
struct EvalOutputs {
  std::string json;      // FusionEvalToJson
  std::string plot;      // PR curves at IoU 0.7 (PNG)
  std::string dump_dir;  // gt.json + METHOD_det.json in `v2v score`'s format (perception/metrics.h)
};
// One evaluation's console report (tables by method, visibility and speed, paired
// differences, receiver times) after writing its files.
StatusOr<std::string> ReportFusionEval(const FusionEvalResult& r, const FusionEvalOptions& o, const EvalOutputs& out);

// `v2v eval` of the fusion methods: one evaluation of o.methods (study "") reported with
// ReportFusionEval, or the study's plan run with RunStudy into `study_dir`. `evaluate` runs
// each evaluation (the caller adds its progress); `print` gets each run's text as it comes.
// A study of several evaluations takes no `out` files. Returns the closing text.
using LabelledEvaluator = std::function<StatusOr<FusionEvalResult>(const FusionEvalOptions&, const std::string& label)>;
StatusOr<std::string> EvaluateOrStudy(const std::string& study, const FusionEvalOptions& o, const EvalOutputs& out,
                                      const std::string& study_dir, const LabelledEvaluator& evaluate,
                                      const std::function<void(const std::string&)>& print);

// Markdown table: method | AP@0.5 (ground truth count) per LiDAR-point bucket and per speed bucket.
std::string VisibilityTable(const FusionEvalResult& r);

}  // namespace v2v::aggregation
