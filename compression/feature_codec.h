// A feature codec turns a BEV feature map (C x H x W float32, the backbone's z) into a
// container bitstream and back. Implementations: raw float32, 8-bit quantisation + zstd
// (the baseline) and the learned scale hyperprior (compression/learned/, libtorch).
//
// Contract for every implementation (tests/compression/feature_codec_battery_test.cc runs the
// same battery against each): Decode(Encode(m)) has m's shape; Decode of any byte string
// returns a map or an error and never crashes; the output is bounded by the container's
// tensor shape limit; Encode is deterministic; Encode never returns more than MaxBytes of the
// map's shape, so a receiver rejects a larger message as too large before decoding it.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "compression/bitstream_container.h"
#include "core/status.h"

namespace v2v::compression {

struct FeatureMap {
  int channels = 0, height = 0, width = 0;
  std::vector<float> data;  // channel-major, row-major within a channel

  int64_t Elements() const { return static_cast<int64_t>(channels) * height * width; }
  Shape3 Shape() const {
    return {static_cast<uint16_t>(channels), static_cast<uint16_t>(height), static_cast<uint16_t>(width)};
  }
  // Shape in the container's range and data of matching size, all finite.
  Status Validate() const;
};

// Rows [row0, row0 + rows) x columns [col0, col0 + cols) of a map, every channel.
struct CellWindow {
  int row0 = 0, rows = 0, col0 = 0, cols = 0;
};

class FeatureCodec {
 public:
  virtual ~FeatureCodec() = default;
  virtual CodecId id() const = 0;
  virtual StatusOr<std::vector<uint8_t>> Encode(const FeatureMap& map) const = 0;
  virtual StatusOr<FeatureMap> Decode(const uint8_t* data, size_t size) const = 0;
  // Decode for a receiver that reads only `window` of the map (V2VNet's star reads the cells
  // its overlap samples): a map of the full shape whose window is Decode's (up to float
  // rounding) and whose other cells are zero or decoded. A codec whose cost does not depend
  // on it decodes everything (this default); the learned one synthesises only the window. A
  // window that is empty or not inside the map is an error.
  virtual StatusOr<FeatureMap> DecodeWindow(const uint8_t* data, size_t size, const CellWindow& window) const;
  // The largest bitstream Encode can produce for a map of this shape (container included).
  virtual size_t MaxBytes(Shape3 shape) const = 0;
};

// OK if `w` is non-empty and inside a height x width map.
Status CheckWindow(const CellWindow& w, int height, int width);

std::unique_ptr<FeatureCodec> MakeRawCodec();
// level: zstd compression level (1..19).
std::unique_ptr<FeatureCodec> MakeQuantZstdCodec(int level = 3);

}  // namespace v2v::compression
