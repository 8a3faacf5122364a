// One frame for outside tools (`v2v sim export`): every SDV's sweep as PCD (pcd_export.h),
// the frame's labels seen from the first SDV with each object's LiDAR points per sweep, and
// the resolved config. Written into a staging directory renamed into place at the end, so a
// failed export never leaves a directory that looks complete.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/setting.h"
#include "core/status.h"
#include "sim/lidar.h"
#include "sim/scene.h"
#include "sim/sim_config.h"

namespace v2v::sim {

// One frame of a snippet with its SDVs' sweeps (what `v2v sim render` draws and export writes).
struct SdvFrame {
  Scene scene;
  int frame = 0;
  std::vector<int> sdvs;          // the recording vehicle first, then the other SDVs
  std::vector<LidarSweep> sweeps;  // sweeps[k]: SDV sdvs[k]'s sweep of the frame
};
struct SdvFrameOptions {
  int64_t seed = -1;  // -1: the first seed of the test split
  int frame = 150;
  int max_sdvs = -1;  // SDVs besides the recording vehicle; -1: every candidate within 70 m
  int threads = 2;    // ray casting
};
// --seed, --frame, --sdvs, --threads (core/setting.h).
std::vector<Setting> SdvFrameSettings(SdvFrameOptions& o);
// OutOfRange for a frame past the snippet. `progress(done, total)` per sweep cast.
StatusOr<SdvFrame> CastSdvFrame(const SimConfig& config, const SdvFrameOptions& o,
                                const std::function<void(int, int)>& progress = nullptr);

// `sweeps[k]` is SDV `sdvs[k]`'s sweep of `frame`; the first SDV is the labels' ego.
// `out_dir` must not exist or be an empty directory (FailedPrecondition otherwise).
Status ExportFrame(const SimConfig& config, const Scene& scene, int frame, const std::vector<int>& sdvs,
                   const std::vector<LidarSweep>& sweeps, const std::string& out_dir);
// Casts the frame `o` names and exports it; `out_dir` is checked before the ray casting.
StatusOr<SdvFrame> CastAndExportFrame(const SimConfig& config, const SdvFrameOptions& o, const std::string& out_dir,
                                      const std::function<void(int, int)>& progress = nullptr);

}  // namespace v2v::sim
