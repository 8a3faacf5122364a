#include "vehicle/recorded_score.h"

#include <cstdio>
#include <nlohmann/json.hpp>

#include "sim/scene.h"
#include "vehicle/experiment_config.h"
#include "vehicle/fleet_results.h"
#include "vehicle/recorded_run.h"

namespace v2v::vehicle {

StatusOr<FleetScore> ScoreRecordings(const std::vector<std::string>& files, std::vector<std::string>* warnings) {
  V2V_ASSIGN_OR_RETURN(const RecordedRun run, ReadRecordedRun(files));
  if (warnings) warnings->insert(warnings->end(), run.warnings.begin(), run.warnings.end());
  V2V_ASSIGN_OR_RETURN(ExperimentConfig config, LoadExperimentConfig(run.config_path));
  if (run.sync_triggers) config.sim.sdv.max_trigger_offset_s = 0;
  const sim::Scene scene = sim::GenerateScene(config.sim, run.seed);
  return ScoreFleet(scene, run.fleet, run.first_frame, run.num_frames, run.frames);
}

StatusOr<RecordedScoreReport> ScoreRecordedRun(const std::vector<std::string>& files, const std::vector<std::string>& against,
                                               int resamples, std::vector<std::string>* warnings) {
  V2V_ASSIGN_OR_RETURN(const FleetScore score, ScoreRecordings(files, warnings));
  RecordedScoreReport r;
  r.text = FleetScoreLine("recorded score (" + std::to_string(files.size()) + " recordings", score);
  nlohmann::json out = nlohmann::json::parse(FleetAccuracyJson(score));
  if (!against.empty()) {
    V2V_ASSIGN_OR_RETURN(const FleetScore reference, ScoreRecordings(against, warnings));
    r.text += FleetScoreLine("reference (" + std::to_string(against.size()) + " recordings", reference);
    int common = 0;
    V2V_ASSIGN_OR_RETURN(const std::vector<perception::PairedDifference> diffs,
                         PairedFleetDifferences(score, reference, {resamples, 2026}, &common));
    char b[256];
    std::snprintf(b, sizeof b, "paired over %d (vehicle, frame)s scored in both, run - reference [95 %% bootstrap interval, %d resamples]:\n",
                  common, resamples);
    r.text += b;
    nlohmann::json paired = nlohmann::json::object();
    for (const perception::PairedDifference& d : diffs) {
      std::snprintf(b, sizeof b, "  %-6s %+7.2f [%+7.2f, %+7.2f]%s\n", d.metric.c_str(), d.observed, d.ci95_lo, d.ci95_hi,
                    perception::Separated(d) ? "" : "  (a tie)");
      r.text += b;
      paired[d.metric] = {{"observed", d.observed}, {"ci95", {d.ci95_lo, d.ci95_hi}}, {"separated", perception::Separated(d)}};
    }
    out["reference"] = nlohmann::json::parse(FleetAccuracyJson(reference));
    out["paired"] = {{"frames", common}, {"resamples", resamples}, {"differences", paired}};
  }
  r.json = out.dump();
  return r;
}

}  // namespace v2v::vehicle
