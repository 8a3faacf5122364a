// Accuracy against a study parameter as a PNG (Cairo): linear x axis, one polyline per
// method, y in percent. For `v2v eval --study delay|pose-noise|density`.
#pragma once

#include <string>
#include <vector>

#include "core/status.h"

namespace v2v::perception {

struct LineSeries {
  std::string name;
  std::vector<double> x, y;  // same length; y in percent
  bool dashed = false;
  int color = -1;  // index into kSeriesColors; -1: the series' position
};

Status WriteLinePlotPng(const std::vector<LineSeries>& series, const std::string& title, const std::string& x_label,
                        const std::string& y_label, const std::string& path);

}  // namespace v2v::perception
