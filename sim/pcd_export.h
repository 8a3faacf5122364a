// Export of a sweep as a PCD file (PCL, binary) with fields x y z intensity t hit, so any
// PCL/ROS tool can open V2V-Sim data. Written atomically.
#pragma once

#include <string>

#include "core/status.h"
#include "sim/lidar.h"

namespace v2v::sim {

Status WriteSweepPcd(const LidarSweep& sweep, const std::string& path);
// Reads back a file written by WriteSweepPcd (for tests and tools). Anything else — another
// field set, a header that disagrees with itself, a truncated file — is a DataLoss error.
StatusOr<LidarSweep> ReadSweepPcd(const std::string& path);

}  // namespace v2v::sim
