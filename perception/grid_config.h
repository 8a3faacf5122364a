// The BEV grid as configuration and as a record inside weights files. Torch-free.
//
// Config: the optional top-level "perception" section of the config file (--config),
//   {"perception": {"grid": {"cell_m": 0.5, "z_min": -0.2, "z_max": 3.8, "z_slices": 8,
//                            "past_sweeps": 5}}}
// Every key is optional (defaults: BevGrid's); unknown keys, wrong types and values that
// do not tile the evaluation region (x ±100 m, y ±40 m, fixed by DESIGN.md) into whole
// output cells are kInvalidArgument. The region and the backbone stride are not
// configurable: the metrics and the network's architecture define them.
//
// Record: the grid's 10 numbers, which every weights file written by this project carries
// ("bev_grid"), so a file used with another grid is a clear error instead of silently
// wrong boxes (a different cell size keeps every tensor shape and would load fine).
#pragma once

#include <string>
#include <vector>

#include "core/status.h"
#include "perception/bev_grid.h"

namespace v2v::perception {

// The grid the config text selects (BevGrid() if the text has no "perception" section).
StatusOr<BevGrid> BevGridFromConfigText(const std::string& json_text);
// {"grid": {...}}: the "perception" section that selects `grid`.
std::string BevGridToConfigJson(const BevGrid& grid);
Status ValidateBevGrid(const BevGrid& grid);

std::vector<double> GridRecord(const BevGrid& grid);
StatusOr<BevGrid> GridFromRecord(const std::vector<double>& record);
bool SameGrid(const BevGrid& a, const BevGrid& b);
// "0.5 m cells, 8 height slices in [-0.2, 3.8) m, 5 sweeps" (what a mismatch message names).
std::string DescribeGrid(const BevGrid& grid);

}  // namespace v2v::perception
