#include "compression/draco_lidar_codec.h"

#include <draco/compression/decode.h>
#include <draco/compression/encode.h>
#include <draco/point_cloud/point_cloud_builder.h>

#include <cmath>
#include <cstring>

#include "compression/bitstream_container.h"

namespace v2v::compression {

StatusOr<std::vector<uint8_t>> EncodeLidarDraco(const std::vector<LidarPoint>& points, const DracoOptions& o) {
  if (points.size() > kMaxLidarPoints) return InvalidArgumentError("too many points for one LiDAR message");
  if (o.position_bits < 1 || o.position_bits > 30 || o.intensity_bits < 1 || o.intensity_bits > 30 || o.speed < 0 ||
      o.speed > 10)
    return InvalidArgumentError("Draco options out of range");
  for (const LidarPoint& p : points)
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z) || !std::isfinite(p.intensity))
      return InvalidArgumentError("LiDAR point holds a non-finite value");
  std::vector<uint8_t> draco_bytes;
  if (!points.empty()) {
    draco::PointCloudBuilder b;
    b.Start(static_cast<draco::PointIndex::ValueType>(points.size()));
    const int pos = b.AddAttribute(draco::GeometryAttribute::POSITION, 3, draco::DT_FLOAT32);
    const int inten = b.AddAttribute(draco::GeometryAttribute::GENERIC, 1, draco::DT_FLOAT32);
    b.SetAttributeValuesForAllPoints(pos, &points[0].x, sizeof(LidarPoint));
    b.SetAttributeValuesForAllPoints(inten, &points[0].intensity, sizeof(LidarPoint));
    std::unique_ptr<draco::PointCloud> cloud = b.Finalize(false);
    if (!cloud) return InternalError("Draco could not build the point cloud");
    draco::Encoder enc;
    enc.SetAttributeQuantization(draco::GeometryAttribute::POSITION, o.position_bits);
    enc.SetAttributeQuantization(draco::GeometryAttribute::GENERIC, o.intensity_bits);
    enc.SetSpeedOptions(o.speed, o.speed);
    enc.SetEncodingMethod(draco::POINT_CLOUD_KD_TREE_ENCODING);
    draco::EncoderBuffer buf;
    const draco::Status s = enc.EncodePointCloudToBuffer(*cloud, &buf);
    if (!s.ok()) return InternalError(std::string("Draco encode: ") + s.error_msg());
    draco_bytes.assign(buf.data(), buf.data() + buf.size());
  }
  std::vector<uint8_t> head(6);
  const uint32_t n = static_cast<uint32_t>(points.size());
  for (int b = 0; b < 4; ++b) head[b] = static_cast<uint8_t>(n >> (8 * b));
  head[4] = static_cast<uint8_t>(o.position_bits);
  head[5] = static_cast<uint8_t>(o.intensity_bits);
  return WriteContainer(CodecId::kDracoLidar, {4, 1, 1}, {}, {head, draco_bytes});
}

namespace {

// Draco sizes its buffers from counts in the stream without bounding them: a forged point
// count makes it allocate tens of GB (found by fuzz/fuzz_draco). So everything before the
// coded values is checked against what our encoder writes before Draco sees the buffer:
// "DRACO", bitstream 2.3 (the older 2.0-2.2 kd-tree paths size attributes from other fields:
// a fuzzed 2.2 buffer asked for 3.4 GB), point cloud (0), kd-tree method (1), no flags (no
// metadata), the int32 point count, then the attribute table: one decoder of two attributes,
// POSITION float32 x3 (id 0) and GENERIC float32 x1 (id 1). With that table fixed every
// buffer Draco allocates is at most a few words per declared point.
uint32_t Le32(const uint8_t* p) {
  uint32_t v = 0;
  for (int b = 0; b < 4; ++b) v |= static_cast<uint32_t>(p[b]) << (8 * b);
  return v;
}

Status CheckDracoHeader(const uint8_t* data, size_t size, uint32_t expected) {
  constexpr size_t kHeader = 11;
  if (size < kHeader + 4 || std::memcmp(data, "DRACO", 5) != 0) return DataLossError("not a Draco buffer");
  if (data[5] != 2 || data[6] != 3)
    return DataLossError("unsupported Draco bitstream " + std::to_string(data[5]) + "." + std::to_string(data[6]));
  if (data[7] != 0 || data[8] != 1) return DataLossError("Draco buffer is not a kd-tree point cloud");
  if (data[9] != 0 || data[10] != 0) return DataLossError("Draco buffer carries flags/metadata this codec never writes");
  if (Le32(data + kHeader) != expected) return DataLossError("Draco point count differs from the message header");
  // decoders, attributes, then per attribute: type, data type, components, normalised, id.
  static constexpr uint8_t kAttributeTable[] = {1, 2, 0, draco::DT_FLOAT32, 3, 0, 0, 4, draco::DT_FLOAT32, 1, 0, 1};
  static_assert(draco::GeometryAttribute::POSITION == 0 && draco::GeometryAttribute::GENERIC == 4);
  constexpr size_t kTableAt = kHeader + 4;
  if (size < kTableAt + sizeof kAttributeTable || std::memcmp(data + kTableAt, kAttributeTable, sizeof kAttributeTable) != 0)
    return DataLossError("Draco attribute table differs from position + intensity");
  // The kd-tree section repeats the point count (after the attribute metadata our encoder
  // writes for its two attributes, the compression level and the bit length), and Draco
  // decodes that many points whatever the header says: a fuzzed ~3e9 there took ~10 s
  // (CI's libFuzzer run; now in fuzz/corpus/fuzz_draco/). It must equal the message's too.
  constexpr size_t kKdTreeCount = 32;
  if (size < kKdTreeCount + 4) return DataLossError("Draco buffer is truncated");
  if (Le32(data + kKdTreeCount) != expected) return DataLossError("Draco kd-tree point count differs from the message header");
  return Status::Ok();
}

}  // namespace

StatusOr<std::vector<LidarPoint>> DecodeDracoBuffer(const uint8_t* data, size_t size, uint32_t expected) {
  if (expected > kMaxLidarPoints) return DataLossError("LiDAR message declares too many points");
  if (expected == 0) {
    if (size != 0) return DataLossError("empty LiDAR message carries Draco data");
    return std::vector<LidarPoint>{};
  }
  V2V_RETURN_IF_ERROR(CheckDracoHeader(data, size, expected));
  draco::DecoderBuffer buf;
  buf.Init(reinterpret_cast<const char*>(data), size);
  draco::Decoder dec;
  std::unique_ptr<draco::PointCloud> cloud;
  try {
    auto decoded = dec.DecodePointCloudFromBuffer(&buf);
    if (!decoded.ok()) return DataLossError(std::string("Draco decode: ") + decoded.status().error_msg());
    cloud = std::move(decoded).value();
  } catch (const std::exception& e) {  // e.g. std::bad_alloc under a memory limit
    return DataLossError(std::string("Draco decode failed: ") + e.what());
  }
  if (cloud->num_points() != expected) return DataLossError("Draco point count differs from the message header");
  const draco::PointAttribute* pos = cloud->GetNamedAttribute(draco::GeometryAttribute::POSITION);
  const draco::PointAttribute* inten = cloud->GetNamedAttribute(draco::GeometryAttribute::GENERIC);
  if (!pos || !inten || pos->num_components() != 3 || inten->num_components() != 1)
    return DataLossError("Draco point cloud lacks position or intensity");
  std::vector<LidarPoint> out(expected);
  for (draco::PointIndex i(0); i < cloud->num_points(); ++i) {
    float xyz[3] = {0, 0, 0}, v = 0;
    if (!pos->ConvertValue<float, 3>(pos->mapped_index(i), xyz) || !inten->ConvertValue<float, 1>(inten->mapped_index(i), &v))
      return DataLossError("Draco attribute value cannot be read");
    if (!std::isfinite(xyz[0]) || !std::isfinite(xyz[1]) || !std::isfinite(xyz[2]) || !std::isfinite(v))
      return DataLossError("Draco decoded a non-finite value");
    out[i.value()] = {xyz[0], xyz[1], xyz[2], v};
  }
  return out;
}

StatusOr<std::vector<LidarPoint>> DecodeLidarDraco(const uint8_t* data, size_t size) {
  V2V_ASSIGN_OR_RETURN(const ContainerView c, ParseContainer(data, size));
  if (c.header.codec != CodecId::kDracoLidar) return InvalidArgumentError("not a Draco LiDAR bitstream");
  if (c.sections.size() != 2 || c.header.section_lengths[0] != 6 || !(c.header.tensor == Shape3{4, 1, 1}))
    return DataLossError("Draco LiDAR bitstream has the wrong layout");
  return DecodeDracoBuffer(c.sections[1], c.header.section_lengths[1], Le32(c.sections[0]));
}

}  // namespace v2v::compression
