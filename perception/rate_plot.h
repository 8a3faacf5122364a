// Rate-accuracy curves as a PNG (Cairo): accuracy (AP, %) against bytes per message on a
// log axis, one polyline per method (e.g. the learned codec's lambda sweep), optional
// horizontal reference lines (e.g. uncompressed accuracy). For `v2v plot rate`.
#pragma once

#include <string>
#include <vector>

#include "core/status.h"

namespace v2v::perception {

struct RatePoint {
  double bytes = 0;
  double accuracy = 0;  // percent
  std::string label;    // drawn next to the point (e.g. "lambda 4")
};

struct RateSeries {
  std::string name;
  std::vector<RatePoint> points;  // drawn in order of bytes
};

struct RateReference {
  std::string name;
  double accuracy = 0;
};

Status WriteRateAccuracyPng(const std::vector<RateSeries>& series, const std::vector<RateReference>& references,
                            const std::string& y_label, const std::string& path);

}  // namespace v2v::perception
