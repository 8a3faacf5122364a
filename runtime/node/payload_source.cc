#include "runtime/node/payload_source.h"

namespace v2v::runtime {

StatusOr<Payload> SyntheticPayloadSource::Produce(uint32_t sender, int frame) {
  Payload p;
  p.codec_id = static_cast<uint16_t>(FeatureCodecId::kQuantZstd);
  p.codec_version = 0;
  p.channels = 32, p.height = 200, p.width = 80;  // nominal z of a 0.5 m, 4x-downsampled grid
  p.bytes.resize(bytes_);
  uint64_t x = (static_cast<uint64_t>(sender) << 32) ^ static_cast<uint64_t>(frame) ^ 0x9E3779B97F4A7C15ull;
  for (size_t i = 0; i < bytes_; i += 8) {
    x ^= x << 13, x ^= x >> 7, x ^= x << 17;  // xorshift: incompressible, like entropy-coded bits
    for (size_t k = 0; k < 8 && i + k < bytes_; ++k) p.bytes[i + k] = static_cast<uint8_t>(x >> (8 * k));
  }
  return p;
}

}  // namespace v2v::runtime
