// One frame for outside tools (`v2v sim export`): every SDV's sweep as PCD (pcd_export.h),
// the frame's labels seen from the first SDV with each object's LiDAR points per sweep, and
// the resolved config. Written into a staging directory renamed into place at the end, so a
// failed export never leaves a directory that looks complete.
#pragma once

#include <string>
#include <vector>

#include "core/status.h"
#include "sim/lidar.h"
#include "sim/scene.h"
#include "sim/sim_config.h"

namespace v2v::sim {

// `sweeps[k]` is SDV `sdvs[k]`'s sweep of `frame`; the first SDV is the labels' ego.
// `out_dir` must not exist or be an empty directory (FailedPrecondition otherwise).
Status ExportFrame(const SimConfig& config, const Scene& scene, int frame, const std::vector<int>& sdvs,
                   const std::vector<LidarSweep>& sweeps, const std::string& out_dir);

}  // namespace v2v::sim
