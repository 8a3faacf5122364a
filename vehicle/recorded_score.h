// `v2v score --mcap`: a fleet's recordings (recorded_run.h) scored against the scenario they
// name with the fleet's own scorer, so the offline score equals the online one; with a
// reference run of the same scenario, the paired differences over the (vehicle, frame)s both
// scored, with 95 % bootstrap intervals (a margin whose interval holds 0 is a tie).
#pragma once

#include <string>
#include <vector>

#include "core/status.h"
#include "vehicle/fleet_scorer.h"

namespace v2v::vehicle {

StatusOr<FleetScore> ScoreRecordings(const std::vector<std::string>& mcap_files, std::vector<std::string>* warnings = nullptr);

struct RecordedScoreReport {
  std::string json;  // FleetAccuracyJson [+ "reference", "paired": {frames, resamples, differences}]
  std::string text;  // the score lines and the paired differences
};
// `against` empty: the run alone.
StatusOr<RecordedScoreReport> ScoreRecordedRun(const std::vector<std::string>& run, const std::vector<std::string>& against,
                                               int resamples, std::vector<std::string>* warnings = nullptr);

}  // namespace v2v::vehicle
