// Raw float32 little-endian in one section: the uncompressed reference (ratio ~1).
#include <cmath>
#include <cstring>

#include "compression/feature_codec.h"

namespace v2v::compression {
namespace {

class RawCodec final : public FeatureCodec {
 public:
  CodecId id() const override { return CodecId::kRawFloat32; }

  StatusOr<std::vector<uint8_t>> Encode(const FeatureMap& m) const override {
    V2V_RETURN_IF_ERROR(m.Validate());
    std::vector<uint8_t> body(m.data.size() * 4);
    std::memcpy(body.data(), m.data.data(), body.size());  // x86-64 and aarch64 are little-endian
    return WriteContainer(id(), m.Shape(), {}, {body});
  }

  size_t MaxBytes(Shape3 s) const override { return kContainerHeaderBytes + static_cast<size_t>(s.Elements()) * 4; }

  StatusOr<FeatureMap> Decode(const uint8_t* data, size_t size) const override {
    V2V_ASSIGN_OR_RETURN(const ContainerView c, ParseContainer(data, size));
    if (c.header.codec != id()) return InvalidArgumentError("not a raw-float32 bitstream");
    if (c.sections.size() != 1 || c.header.section_lengths[0] != c.header.tensor.Elements() * 4)
      return DataLossError("raw bitstream section does not match its tensor shape");
    FeatureMap m{c.header.tensor.c, c.header.tensor.h, c.header.tensor.w, {}};
    m.data.resize(static_cast<size_t>(m.Elements()));
    std::memcpy(m.data.data(), c.sections[0], m.data.size() * 4);
    for (float v : m.data)
      if (!std::isfinite(v)) return DataLossError("raw bitstream holds a non-finite value");
    return m;
  }
};

}  // namespace

std::unique_ptr<FeatureCodec> MakeRawCodec() { return std::make_unique<RawCodec>(); }

}  // namespace v2v::compression
