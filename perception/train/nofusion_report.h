// What `v2v eval --method nofusion` prints and writes of an EvaluateNoFusion result
// (trainer.h): the metrics table with the > 20-points AP, the per-stage times and the codec
// line; and the JSON of `--out` (perception::MetricsToJson plus the run's facts; the schema of
// docs/metrics.md).
#pragma once

#include <string>

#include "perception/train/trainer.h"

namespace v2v::perception {

std::string NoFusionEvalSummary(const EvalResult& r, const EvalOptions& o);
std::string NoFusionEvalJson(const EvalResult& r, const EvalOptions& o);

}  // namespace v2v::perception
