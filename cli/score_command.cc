// `v2v score`: scores detections from files, so outside detectors can be scored and our
// scorer checked against other implementations (format: docs/metrics.md).
#include <cstdio>
#include <iostream>
#include <memory>

#include "cli/commands.h"
#include "core/atomic_file.h"
#include "perception/metrics.h"
#include "perception/pr_plot.h"

namespace v2v::cli {

void AddScoreCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("score", "score detections against ground truth: AP@0.5/0.7, l2 at 1/2/3 s, TCR");
  struct Args {
    std::string gt, det, json, plot;
    double min_score = 0.0;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("--gt", a->gt, "ground-truth file (JSON)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--det", a->det, "detections file (JSON)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--json", a->json, "also write the metrics and PR curves as JSON");
  cmd->add_option("--plot", a->plot, "also write the precision-recall curves as PNG");
  cmd->add_option("--min-score", a->min_score, "drop detections scoring below this first (score at a fixed threshold)")
      ->capture_default_str()->check(CLI::Range(0.0, 1.0));
  cmd->callback([a] {
    auto frames = perception::LoadScoringFiles(a->gt, a->det);
    Check(frames.status());
    const perception::Metrics m = perception::Evaluate(perception::DropBelowScore(*std::move(frames), a->min_score));
    std::cout << perception::MetricsTable(m);
    if (!a->json.empty()) Check(WriteFileAtomically(a->json, perception::MetricsToJson(m) + "\n"));
    if (!a->plot.empty())
      Check(perception::WritePrCurvePng({{"IoU 0.5", &m.ap50}, {"IoU 0.7", &m.ap70}}, a->plot));
  });
}

}  // namespace v2v::cli
