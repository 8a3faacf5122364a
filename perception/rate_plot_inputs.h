// The rate-accuracy curves of `v2v plot rate` from `v2v eval --out` JSON files: each input is
// SERIES[:LABEL]=FILE; a file evaluated with a codec adds the point (its bytes per message,
// its metric) to SERIES, one without a codec becomes a reference line named SERIES.
#pragma once

#include <string>
#include <vector>

#include "core/status.h"
#include "perception/rate_plot.h"

namespace v2v::perception {

struct RateCurves {
  std::vector<RateSeries> series;
  std::vector<RateReference> references;
};

// `metric`: a number at the files' top level ("ap50", "ap70"), in percent or fraction as the
// files have it. Errors name the input: malformed, unreadable, not JSON, no such metric.
StatusOr<RateCurves> RateCurvesOfEvalFiles(const std::vector<std::string>& inputs, const std::string& metric);

}  // namespace v2v::perception
