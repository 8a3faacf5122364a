#include "perception/grid_config.h"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "core/setting.h"
#include "core/setting_json.h"

namespace v2v::perception {
namespace {

using json = nlohmann::json;

bool Whole(double v) { return std::abs(v - std::round(v)) < 1e-6; }

// The grid's configurable fields (core/setting.h): read, checked and written from this list.
std::vector<Setting> GridSettings(BevGrid& g) {
  return {
      Setting("cell_m", nullptr, "voxel size (m); z cells are 4x that", &g.cell_m).Range(0.1, 2.0),
      Setting("z_min", nullptr, "lowest height voxelised (m, ego frame)", &g.z_min),
      Setting("z_max", nullptr, "height above which points are dropped (m)", &g.z_max),
      Setting("z_slices", nullptr, "height slices between z_min and z_max", &g.z_slices).Range(1, 32),
      Setting("past_sweeps", nullptr, "sweeps stacked in the channels, the current one included", &g.past_sweeps).Range(1, 10),
  };
}

}  // namespace

Status ValidateBevGrid(const BevGrid& grid) {
  BevGrid g = grid;  // the settings bind mutable fields
  const std::string e = FirstSettingError(GridSettings(g), "perception.grid.");
  if (!e.empty()) return InvalidArgumentError(e);
  const double rows = (g.x_max - g.x_min) / g.cell_m, cols = (g.y_max - g.y_min) / g.cell_m;
  if (!Whole(rows) || !Whole(cols) || static_cast<int>(std::round(rows)) % g.downsample != 0 ||
      static_cast<int>(std::round(cols)) % g.downsample != 0)
    return InvalidArgumentError("perception.grid.cell_m must divide the region (200 m x 80 m) into a multiple of " +
                                std::to_string(g.downsample) + " cells each way (e.g. 0.25, 0.4, 0.5, 1.0)");
  if (!(std::isfinite(g.z_min) && std::isfinite(g.z_max) && g.z_min < g.z_max && g.z_max - g.z_min <= 20.0))
    return InvalidArgumentError("perception.grid needs z_min < z_max, at most 20 m apart");
  return Status::Ok();
}

StatusOr<BevGrid> BevGridFromConfigText(const std::string& text) {
  const json root = json::parse(text, nullptr, /*allow_exceptions=*/false, /*ignore_comments=*/true);
  if (root.is_discarded() || !root.is_object()) return InvalidArgumentError("config is not a JSON object");
  BevGrid g;
  auto p = root.find("perception");
  if (p == root.end()) return g;
  V2V_RETURN_IF_ERROR(ReadSettings(*p, "config", "perception.", {}, {"grid"}));
  auto s = p->find("grid");
  if (s == p->end()) return g;
  V2V_RETURN_IF_ERROR(ReadSettings(*s, "config", "perception.grid.", GridSettings(g)));
  V2V_RETURN_IF_ERROR(ValidateBevGrid(g));
  return g;
}

std::string BevGridToConfigJson(const BevGrid& grid) {
  BevGrid g = grid;
  return nlohmann::ordered_json{{"grid", SettingsToJson(GridSettings(g))}}.dump();
}

std::vector<double> GridRecord(const BevGrid& g) {
  return {g.x_min, g.x_max, g.y_min, g.y_max, g.cell_m, g.z_min, g.z_max,
          static_cast<double>(g.z_slices), static_cast<double>(g.past_sweeps), static_cast<double>(g.downsample)};
}

StatusOr<BevGrid> GridFromRecord(const std::vector<double>& r) {
  if (r.size() != 10) return DataLossError("grid record has " + std::to_string(r.size()) + " values, expected 10");
  for (double v : r)
    if (!std::isfinite(v)) return DataLossError("grid record holds a non-finite value");
  BevGrid g;
  g.x_min = r[0], g.x_max = r[1], g.y_min = r[2], g.y_max = r[3], g.cell_m = r[4], g.z_min = r[5], g.z_max = r[6];
  if (!Whole(r[7]) || !Whole(r[8]) || !Whole(r[9]) || r[9] < 1 || r[9] > 64) return DataLossError("grid record holds a non-integer count");
  g.z_slices = static_cast<int>(r[7]), g.past_sweeps = static_cast<int>(r[8]), g.downsample = static_cast<int>(r[9]);
  return g;
}

bool SameGrid(const BevGrid& a, const BevGrid& b) {
  const std::vector<double> ra = GridRecord(a), rb = GridRecord(b);
  for (size_t i = 0; i < ra.size(); ++i)
    if (std::abs(ra[i] - rb[i]) > 1e-9) return false;
  return true;
}

std::string DescribeGrid(const BevGrid& g) {
  char buf[200];
  std::snprintf(buf, sizeof(buf), "%g m cells over x [%g, %g) y [%g, %g), %d height slices in [%g, %g) m, %d sweeps, stride %d",
                g.cell_m, g.x_min, g.x_max, g.y_min, g.y_max, g.z_slices, g.z_min, g.z_max, g.past_sweeps, g.downsample);
  return buf;
}

}  // namespace v2v::perception
