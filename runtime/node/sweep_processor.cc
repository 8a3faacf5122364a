#include "runtime/node/sweep_processor.h"

namespace v2v::runtime {

StatusOr<OutgoingMessage> SyntheticProcessor::Produce(int frame, int64_t) {
  FeatureFrame f;
  f.codec_id = static_cast<uint16_t>(FeatureCodecId::kQuantZstd);
  f.codec_version = 0;
  f.channels = 32, f.height = 200, f.width = 80;  // nominal z of a 0.5 m, 4x-downsampled grid
  f.bitstream.resize(bytes_);
  uint64_t x = (static_cast<uint64_t>(sender_) << 32) ^ static_cast<uint64_t>(frame) ^ 0x9E3779B97F4A7C15ull;
  for (size_t i = 0; i < bytes_; i += 8) {
    x ^= x << 13, x ^= x >> 7, x ^= x << 17;  // xorshift: incompressible, like entropy-coded bits
    for (size_t k = 0; k < 8 && i + k < bytes_; ++k) f.bitstream[i + k] = static_cast<uint8_t>(x >> (8 * k));
  }
  return OutgoingMessage(std::move(f));
}

}  // namespace v2v::runtime
