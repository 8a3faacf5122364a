// CRC-32C (Castagnoli) of a byte buffer: the checksum of FeatureFrame, LidarFrame and the
// bitstream container. Uses Boost.CRC (no packaged crc32c library in Debian bookworm).
#pragma once

#include <cstddef>
#include <cstdint>

namespace v2v {

uint32_t Crc32c(const uint8_t* data, size_t size);

}  // namespace v2v
