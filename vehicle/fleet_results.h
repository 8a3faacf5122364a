// After a `v2v fleet` run: the online scorer's frames scored against ground truth, the
// optional consistency check against the offline reference (--verify), both added to the
// report (report.json "accuracy" / "consistency") and printed as a table.
#pragma once

#include <string>
#include <vector>

#include "core/status.h"
#include "sim/scene.h"
#include "vehicle/fleet_scorer.h"
#include "vehicle/vehicle_pipeline.h"

namespace v2v::vehicle {

// The "accuracy" section of a fleet report: all frames, per vehicle, frames scored and missing
// (perception::MetricsToJson without the PR curves); `v2v score --mcap` prints the same.
std::string FleetAccuracyJson(const vehicle::FleetScore& score);
// The one-line summary of it: "<what>, N vehicle-frames, M missing): AP@0.5 ..." (`what` opens
// the parenthesis, e.g. "online score (v2vnet").
std::string FleetScoreLine(const std::string& what, const vehicle::FleetScore& score);

struct FleetResultsOptions {
  std::string out_dir;  // holds node_<id>.jsonl and report.json
  bool verify = false;
  vehicle::PipelineOptions pipeline;
  perception::BevGrid grid;  // the nodes' grid (for --verify's offline reference)
};

struct FleetResults {
  std::string table;
  bool verified = true;  // false only when --verify found a difference
};

// `report_json` (the launcher's report) gains the sections and is rewritten to out_dir.
StatusOr<FleetResults> AddFleetResults(const FleetResultsOptions& options, const sim::Scene& scene,
                                       const std::vector<uint32_t>& sdvs, int first_frame, int num_frames,
                                       const vehicle::FleetScorer& scorer, std::string* report_json);

}  // namespace v2v::vehicle
