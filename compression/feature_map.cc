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

}  // namespace v2v::compression
