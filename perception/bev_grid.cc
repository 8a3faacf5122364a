#include "perception/bev_grid.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace v2v::perception {

VoxelizeStats Voxelize(const BevGrid& g, const std::vector<SweepView>& sweeps, float* out) {
  VoxelizeStats st;
  const int rows = g.Rows(), cols = g.Cols();
  const size_t plane = static_cast<size_t>(rows) * static_cast<size_t>(cols);
  std::memset(out, 0, sizeof(float) * plane * static_cast<size_t>(g.Channels()));
  const double inv_cell = 1.0 / g.cell_m, inv_dz = g.z_slices / (g.z_max - g.z_min);
  const int n = std::min<int>(g.past_sweeps, static_cast<int>(sweeps.size()));
  for (int t = 0; t < n; ++t) {
    const SweepView& s = sweeps[static_cast<size_t>(t)];
    const double c = std::cos(s.to_current.heading()), sn = std::sin(s.to_current.heading());
    const double tx = s.to_current.x(), ty = s.to_current.y();
    float* base = out + plane * static_cast<size_t>(t * g.z_slices);
    for (size_t i = 0; i < s.count; ++i) {
      const BevPoint& p = s.points[i];
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
        ++st.invalid;
        continue;
      }
      const double x = c * p.x - sn * p.y + tx, y = sn * p.x + c * p.y + ty;
      const int r = static_cast<int>(std::floor((x - g.x_min) * inv_cell));
      const int col = static_cast<int>(std::floor((y - g.y_min) * inv_cell));
      const int k = static_cast<int>(std::floor((p.z - g.z_min) * inv_dz));
      if (r < 0 || r >= rows || col < 0 || col >= cols || k < 0 || k >= g.z_slices) {
        ++st.outside;
        continue;
      }
      base[plane * static_cast<size_t>(k) + static_cast<size_t>(r) * static_cast<size_t>(cols) + static_cast<size_t>(col)] = 1.0f;
      ++st.used;
    }
  }
  return st;
}

}  // namespace v2v::perception
