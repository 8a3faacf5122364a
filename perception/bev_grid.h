// BevGrid: the geometry shared by voxeliser, network targets and decoding, and the
// voxeliser itself (PIXOR / IntentNet style: height slices of the past sweeps stacked in
// channels).
//
// Cells cover x in [x_min, x_max) (rows) and y in [y_min, y_max) (columns) of the ego
// frame; channel t * z_slices + k is occupancy of height slice k in sweep t (t = 0 is the
// current sweep, t = 1 the one before, ...). Past sweeps are ego-motion compensated by the
// caller-supplied transform into the current frame. Points outside the grid or height
// range, and non-finite points, are skipped (counted).
#pragma once

#include <cstdint>
#include <vector>

#include "core/se2.h"

namespace v2v::perception {

struct BevGrid {
  double x_min = -100.0, x_max = 100.0;  // evaluation region (DESIGN.md)
  double y_min = -40.0, y_max = 40.0;
  double cell_m = 0.5;
  double z_min = -0.2, z_max = 3.8;
  int z_slices = 8;
  int past_sweeps = 5;
  int downsample = 4;  // backbone stride: z is rows/4 x cols/4

  int Rows() const { return static_cast<int>((x_max - x_min) / cell_m + 0.5); }
  int Cols() const { return static_cast<int>((y_max - y_min) / cell_m + 0.5); }
  int Channels() const { return past_sweeps * z_slices; }
  int OutRows() const { return Rows() / downsample; }
  int OutCols() const { return Cols() / downsample; }
  double OutCell() const { return cell_m * downsample; }
  // Centre of output cell (r, c) in the ego frame.
  double OutCellX(int r) const { return x_min + (r + 0.5) * OutCell(); }
  double OutCellY(int c) const { return y_min + (c + 0.5) * OutCell(); }
};

struct BevPoint {
  float x, y, z, intensity;
};

// One sweep for the voxeliser: its points in its own frame and the transform that brings
// them into the current ego frame (identity for the current sweep).
struct SweepView {
  const BevPoint* points = nullptr;
  size_t count = 0;
  Se2 to_current;
};

struct VoxelizeStats {
  size_t used = 0, outside = 0, invalid = 0;
};

// Writes the occupancy tensor (Channels x Rows x Cols floats, row-major) into `out`, which
// must hold Channels() * Rows() * Cols() values. sweeps[t] is sweep t (missing ones stay 0).
VoxelizeStats Voxelize(const BevGrid& grid, const std::vector<SweepView>& sweeps, float* out);

}  // namespace v2v::perception
