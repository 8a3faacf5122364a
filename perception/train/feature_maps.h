// Real backbone features for codec benchmarks and tests: z of chosen frames of a split,
// computed with the frozen pretrained network, plus the LiDAR points of each frame's
// current sweep (for the Draco benchmark). Torch-free interface.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "compression/draco_lidar_codec.h"
#include "compression/feature_codec.h"
#include "core/status.h"
#include "perception/bev_grid.h"
#include "sim/dataset.h"
#include "sim/sim_config.h"

namespace v2v::perception {

struct FrameFeatures {
  uint64_t snippet = 0;
  int frame = 0;
  compression::FeatureMap z;
  std::vector<compression::LidarPoint> sweep;  // the ego's current sweep
};

// Frames first_frame, first_frame + stride, ... of the first `snippets` snippets of `split`,
// seen from each snippet's recording vehicle.
StatusOr<std::vector<FrameFeatures>> ComputeFeatureMaps(const sim::SimConfig& c, const BevGrid& g, const std::string& weights,
                                                        sim::Split split, int snippets, int frame_stride, int threads,
                                                        const std::function<void(int, int)>& progress = nullptr);

}  // namespace v2v::perception
