// LiDAR Fusion's message codec: a point set (x, y, z, intensity) compressed with Draco's
// kd-tree point-cloud coder, inside the bitstream container (codec kDracoLidar).
//
// Container use: tensor shape is {4, 1, 1} (one 4-value record per point); section 0 is a
// 6-byte LiDAR header (uint32 point count, position bits, intensity bits), section 1 the
// Draco buffer. The point count is bounded (kMaxLidarPoints) and checked against what Draco
// decodes. Draco reorders points (kd-tree order); decoded positions are within half a
// quantisation step per axis of some original point.
#pragma once

#include <cstdint>
#include <vector>

#include "core/status.h"

namespace v2v::compression {

struct LidarPoint {
  float x = 0, y = 0, z = 0, intensity = 0;
};

struct DracoOptions {
  int position_bits = 14;   // quantisation of x, y, z over the cloud's bounding cube (1..30)
  int intensity_bits = 8;   // quantisation of intensity (1..30)
  int speed = 5;            // Draco encode/decode speed, 0 (best ratio) .. 10 (fastest)
};

inline constexpr uint32_t kMaxLidarPoints = 1u << 20;

StatusOr<std::vector<uint8_t>> EncodeLidarDraco(const std::vector<LidarPoint>& points, const DracoOptions& options = {});
StatusOr<std::vector<LidarPoint>> DecodeLidarDraco(const uint8_t* data, size_t size);

// Raw Draco buffer decode, without the container (the fuzz target's entry point).
StatusOr<std::vector<LidarPoint>> DecodeDracoBuffer(const uint8_t* data, size_t size, uint32_t expected_points);

}  // namespace v2v::compression
