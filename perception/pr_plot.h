// Precision-recall curves as a PNG (Cairo), for `v2v score --plot` and `v2v eval`.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "core/status.h"
#include "perception/metrics.h"

namespace v2v::perception {

// One curve per (label, AP result). Written atomically; kIoError if it cannot be written.
Status WritePrCurvePng(const std::vector<std::pair<std::string, const ApResult*>>& curves, const std::string& path);

}  // namespace v2v::perception
