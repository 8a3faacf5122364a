// Baseline feature codec: per-channel 8-bit uniform quantisation between the channel's min
// and max, then zstd. Section 0: per-channel (min, max) float32 pairs; section 1: the zstd
// frame of C*H*W bytes.
#include <zstd.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "compression/feature_codec.h"

namespace v2v::compression {
namespace {

class QuantZstdCodec final : public FeatureCodec {
 public:
  explicit QuantZstdCodec(int level) : level_(std::clamp(level, 1, 19)) {}
  CodecId id() const override { return CodecId::kQuantZstd; }

  StatusOr<std::vector<uint8_t>> Encode(const FeatureMap& m) const override {
    V2V_RETURN_IF_ERROR(m.Validate());
    const size_t plane = static_cast<size_t>(m.height) * m.width;
    std::vector<uint8_t> ranges(static_cast<size_t>(m.channels) * 8);
    std::vector<uint8_t> q(m.data.size());
    for (int c = 0; c < m.channels; ++c) {
      const float* v = m.data.data() + c * plane;
      const auto [lo_it, hi_it] = std::minmax_element(v, v + plane);
      const float lo = *lo_it, hi = *hi_it;
      std::memcpy(ranges.data() + 8 * c, &lo, 4);
      std::memcpy(ranges.data() + 8 * c + 4, &hi, 4);
      const float scale = hi > lo ? 255.0f / (hi - lo) : 0.0f;
      for (size_t i = 0; i < plane; ++i)
        q[c * plane + i] = static_cast<uint8_t>(std::clamp(std::lround((v[i] - lo) * scale), 0L, 255L));
    }
    std::vector<uint8_t> z(ZSTD_compressBound(q.size()));
    const size_t n = ZSTD_compress(z.data(), z.size(), q.data(), q.size(), level_);
    if (ZSTD_isError(n)) return InternalError(std::string("zstd: ") + ZSTD_getErrorName(n));
    z.resize(n);
    return WriteContainer(id(), m.Shape(), {}, {ranges, z});
  }

  // Per-channel ranges, then at most zstd's bound on the 8-bit codes.
  size_t MaxBytes(Shape3 s) const override {
    return kContainerHeaderBytes + 8u * s.c + ZSTD_compressBound(static_cast<size_t>(s.Elements()));
  }

  StatusOr<FeatureMap> Decode(const uint8_t* data, size_t size) const override {
    V2V_ASSIGN_OR_RETURN(const ContainerView c, ParseContainer(data, size));
    if (c.header.codec != id()) return InvalidArgumentError("not a quant8-zstd bitstream");
    const Shape3 s = c.header.tensor;
    if (c.sections.size() != 2 || c.header.section_lengths[0] != static_cast<uint32_t>(s.c) * 8)
      return DataLossError("quant8-zstd bitstream has the wrong sections for its shape");
    const size_t elements = static_cast<size_t>(s.Elements());
    // The frame must declare exactly the tensor's size before anything is allocated for it.
    const unsigned long long declared = ZSTD_getFrameContentSize(c.sections[1], c.header.section_lengths[1]);
    if (declared != elements) return DataLossError("zstd frame does not declare the tensor's size");
    std::vector<uint8_t> q(elements);
    const size_t n = ZSTD_decompress(q.data(), q.size(), c.sections[1], c.header.section_lengths[1]);
    if (ZSTD_isError(n) || n != elements) return DataLossError("zstd frame is corrupted");
    FeatureMap m{s.c, s.h, s.w, std::vector<float>(elements)};
    const size_t plane = static_cast<size_t>(s.h) * s.w;
    for (int ch = 0; ch < s.c; ++ch) {
      float lo, hi;
      std::memcpy(&lo, c.sections[0] + 8 * ch, 4);
      std::memcpy(&hi, c.sections[0] + 8 * ch + 4, 4);
      if (!std::isfinite(lo) || !std::isfinite(hi) || hi < lo || !std::isfinite(hi - lo)) return DataLossError("quant8-zstd channel range is invalid");
      const float step = (hi - lo) / 255.0f;
      for (size_t i = 0; i < plane; ++i) m.data[ch * plane + i] = lo + step * q[ch * plane + i];
    }
    return m;
  }

 private:
  int level_;
};

}  // namespace

std::unique_ptr<FeatureCodec> MakeQuantZstdCodec(int level) { return std::make_unique<QuantZstdCodec>(level); }

}  // namespace v2v::compression
