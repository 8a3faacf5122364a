// `v2v score`: scores detections from files, so outside detectors can be scored and our
// scorer checked against other implementations (format: docs/metrics.md).
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "core/atomic_file.h"
#include "perception/metrics.h"
#include "perception/pr_plot.h"
#include "vehicle/recorded_score.h"

namespace v2v::cli {
void AddScoreCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("score", "score detections against ground truth: AP@0.5/0.7, l2 at 1/2/3 s, TCR");
  struct Args {
    std::string gt, det, json, plot;
    std::vector<std::string> mcap, against;
    int resamples = 1000;
    double min_score = 0.0;
  };
  auto a = std::make_shared<Args>();
  auto* gt = cmd->add_option("--gt", a->gt, "ground-truth file (JSON)")->check(CLI::ExistingFile);
  auto* det = cmd->add_option("--det", a->det, "detections file (JSON)")->check(CLI::ExistingFile);
  auto* mcap = cmd->add_option("--mcap", a->mcap, "instead: a fleet's recordings (`v2v fleet --record DIR`: DIR/*.mcap), scored "
                                                  "against the scenario they name, as the fleet's online scorer does")
                   ->check(CLI::ExistingFile);
  gt->excludes(mcap);
  det->excludes(mcap);
  cmd->add_option("--against", a->against, "with --mcap: another run of the same scenario (its recordings), paired frame by frame: "
                                           "the differences with 95 % bootstrap intervals")
      ->check(CLI::ExistingFile)->needs(mcap);
  cmd->add_option("--bootstrap", a->resamples, "with --against: bootstrap resamples")->capture_default_str()->check(CLI::Range(100, 100000));
  cmd->add_option("--json", a->json, "also write the metrics and PR curves as JSON");
  cmd->add_option("--plot", a->plot, "also write the precision-recall curves as PNG");
  cmd->add_option("--min-score", a->min_score, "drop detections scoring below this first (score at a fixed threshold)")
      ->capture_default_str()->check(CLI::Range(0.0, 1.0));
  cmd->callback([a] {
    std::string text, json;
    if (!a->mcap.empty()) {  // the run's recordings; with --against, paired with that run's
      if (a->min_score > 0) throw CommandError("score --mcap scores every box, as the fleet does (--min-score does not apply)");
      std::vector<std::string> warnings;
      auto r = vehicle::ScoreRecordedRun(a->mcap, a->against, a->resamples, &warnings);
      for (const std::string& w : warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
      Check(r.status());
      text = r->text, json = r->json;
    } else {
      if (a->gt.empty() || a->det.empty()) throw CommandError("score: give --gt and --det, or --mcap");
      auto frames = perception::LoadScoringFiles(a->gt, a->det);
      Check(frames.status());
      const perception::Metrics m = perception::Evaluate(perception::DropBelowScore(*std::move(frames), a->min_score));
      text = perception::MetricsTable(m), json = perception::MetricsToJson(m);
      if (!a->plot.empty()) Check(perception::WritePrCurvePng({{"IoU 0.5", &m.ap50}, {"IoU 0.7", &m.ap70}}, a->plot));
    }
    std::cout << text;
    if (!a->json.empty()) Check(WriteFileAtomically(a->json, json + "\n"));
  });
}

}  // namespace v2v::cli
