// BEV pictures of a V2V-Sim frame (PNG, Cairo): buildings, every SDV's LiDAR points in its
// own colour, ground-truth boxes, SDVs marked, the ego's 70 m candidate range and the
// evaluation region. Two panels side by side — "ego only" and "all SDVs" — show what
// occlusion hides from one viewpoint and what the other vehicles reveal; boxes are
// outlined green when the panel's sweeps put at least one point on them, red when none.
#pragma once

#include <string>
#include <vector>

#include "core/rotated_box.h"
#include "core/status.h"
#include "sim/lidar.h"
#include "sim/scene.h"

namespace v2v::sim {

struct BevRenderOptions {
  double half_x_m = 100.0;  // view extent around the ego, ego frame
  double half_y_m = 70.0;
  double pixels_per_m = 4.0;
  bool both_panels = true;  // false: only the "all SDVs" panel
  // Drawn on the "all SDVs" panel in cyan (ego frame), e.g. a fleet vehicle's fused output.
  std::vector<RotatedBox> detections;
  std::string detections_label = "detections";
};

// Renders frame `frame` with `sweeps` (sweeps[0] must be the ego's) and writes `png_path`
// atomically. Returns kIoError when the file cannot be written.
Status RenderBevPng(const Scene& scene, int frame, const std::vector<LidarSweep>& sweeps, const std::string& png_path,
                    const BevRenderOptions& options = BevRenderOptions());

}  // namespace v2v::sim
