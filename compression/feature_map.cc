#include <cmath>

#include "compression/feature_codec.h"

namespace v2v::compression {

Status FeatureMap::Validate() const {
  if (channels <= 0 || height <= 0 || width <= 0 || channels > 65535 || height > 65535 || width > 65535 ||
      Elements() > kMaxTensorElements)
    return InvalidArgumentError("feature map shape " + std::to_string(channels) + "x" + std::to_string(height) + "x" +
                                std::to_string(width) + " is empty or too large");
  if (static_cast<int64_t>(data.size()) != Elements())
    return InvalidArgumentError("feature map has " + std::to_string(data.size()) + " values for its shape");
  for (float v : data)
    if (!std::isfinite(v)) return InvalidArgumentError("feature map holds a non-finite value");
  return Status::Ok();
}

Status CheckWindow(const CellWindow& w, int height, int width) {
  if (w.rows <= 0 || w.cols <= 0 || w.row0 < 0 || w.col0 < 0 || w.row0 > height - w.rows || w.col0 > width - w.cols)
    return InvalidArgumentError("cell window rows " + std::to_string(w.row0) + "+" + std::to_string(w.rows) + ", cols " +
                                std::to_string(w.col0) + "+" + std::to_string(w.cols) + " is not inside a " +
                                std::to_string(height) + "x" + std::to_string(width) + " map");
  return Status::Ok();
}

StatusOr<FeatureMap> FeatureCodec::DecodeWindow(const uint8_t* data, size_t size, const CellWindow& window) const {
  V2V_ASSIGN_OR_RETURN(FeatureMap m, Decode(data, size));
  V2V_RETURN_IF_ERROR(CheckWindow(window, m.height, m.width));
  return m;
}

}  // namespace v2v::compression
