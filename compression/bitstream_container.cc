#include "compression/bitstream_container.h"

#include <cstdio>
#include <cstring>

#include "core/crc32c.h"

namespace v2v::compression {
namespace {

constexpr uint8_t kMagic[4] = {'V', '2', 'V', 'B'};

void Put16(uint8_t* p, uint16_t v) {
  p[0] = static_cast<uint8_t>(v);
  p[1] = static_cast<uint8_t>(v >> 8);
}
void Put32(uint8_t* p, uint32_t v) {
  for (int b = 0; b < 4; ++b) p[b] = static_cast<uint8_t>(v >> (8 * b));
}
uint16_t Get16(const uint8_t* p) { return static_cast<uint16_t>(p[0] | (p[1] << 8)); }
uint32_t Get32(const uint8_t* p) {
  uint32_t v = 0;
  for (int b = 0; b < 4; ++b) v |= static_cast<uint32_t>(p[b]) << (8 * b);
  return v;
}
void PutShape(uint8_t* p, Shape3 s) {
  Put16(p, s.c);
  Put16(p + 2, s.h);
  Put16(p + 4, s.w);
}
Shape3 GetShape(const uint8_t* p) { return {Get16(p), Get16(p + 2), Get16(p + 4)}; }

bool ShapeOk(Shape3 s) { return s.c > 0 && s.h > 0 && s.w > 0 && s.Elements() <= kMaxTensorElements; }

Status Reject(ContainerError e, ContainerError* out, const std::string& what) {
  if (out) *out = e;
  return DataLossError(std::string("bitstream rejected (") + ContainerErrorName(e) + "): " + what);
}

}  // namespace

bool IsKnownCodec(uint8_t id) { return id == 0 || id == 1 || id == 2 || id == 3 || id == 16; }

const char* CodecName(CodecId id) {
  switch (id) {
    case CodecId::kRawFloat32: return "raw-float32";
    case CodecId::kQuantZstd: return "quant8-zstd";
    case CodecId::kLearnedHyperprior: return "learned-hyperprior";
    case CodecId::kLearnedSparse: return "learned-sparse";
    case CodecId::kDracoLidar: return "draco-lidar";
  }
  return "unknown";
}

const char* ContainerErrorName(ContainerError e) {
  switch (e) {
    case ContainerError::kNone: return "none";
    case ContainerError::kTruncated: return "truncated";
    case ContainerError::kBadMagic: return "bad_magic";
    case ContainerError::kUnsupportedVersion: return "unsupported_version";
    case ContainerError::kUnknownCodec: return "unknown_codec";
    case ContainerError::kBadFlags: return "bad_flags";
    case ContainerError::kBadShape: return "bad_shape";
    case ContainerError::kBadSectionCount: return "bad_section_count";
    case ContainerError::kSectionLengthMismatch: return "section_length_mismatch";
    case ContainerError::kHeaderCrc: return "header_crc";
    case ContainerError::kPayloadCrc: return "payload_crc";
    case ContainerError::kOversized: return "oversized";
  }
  return "unknown";
}

StatusOr<std::vector<uint8_t>> WriteContainer(CodecId codec, Shape3 tensor, const std::vector<Shape3>& latents,
                                              const std::vector<std::vector<uint8_t>>& sections) {
  if (!ShapeOk(tensor)) return InvalidArgumentError("tensor shape is empty or too large");
  if (latents.size() > static_cast<size_t>(kMaxLatents)) return InvalidArgumentError("too many latent shapes");
  for (const Shape3& s : latents)
    if (!ShapeOk(s)) return InvalidArgumentError("latent shape is empty or too large");
  if (sections.empty() || sections.size() > static_cast<size_t>(kMaxSections))
    return InvalidArgumentError("a container holds 1..4 sections");
  size_t total = kContainerHeaderBytes;
  for (const auto& s : sections) total += s.size();
  if (total > kMaxContainerBytes) return InvalidArgumentError("container would exceed " + std::to_string(kMaxContainerBytes) + " bytes");
  std::vector<uint8_t> out(total, 0);
  uint8_t* h = out.data();
  std::memcpy(h, kMagic, 4);
  h[4] = kContainerVersion;
  h[5] = static_cast<uint8_t>(codec);
  Put16(h + 6, 0);
  PutShape(h + 8, tensor);
  h[14] = static_cast<uint8_t>(latents.size());
  h[15] = static_cast<uint8_t>(sections.size());
  for (size_t i = 0; i < latents.size(); ++i) PutShape(h + 16 + 6 * i, latents[i]);
  size_t p = kContainerHeaderBytes;
  for (size_t i = 0; i < sections.size(); ++i) {
    Put32(h + 28 + 4 * i, static_cast<uint32_t>(sections[i].size()));
    if (!sections[i].empty()) std::memcpy(out.data() + p, sections[i].data(), sections[i].size());
    p += sections[i].size();
  }
  Put32(h + 44, Crc32c(out.data() + kContainerHeaderBytes, total - kContainerHeaderBytes));
  Put32(h + 48, Crc32c(h, 48));
  return out;
}

StatusOr<ContainerView> ParseContainer(const uint8_t* data, size_t size, ContainerError* error) {
  if (error) *error = ContainerError::kNone;
  if (size > kMaxContainerBytes) return Reject(ContainerError::kOversized, error, std::to_string(size) + " bytes");
  if (size < kContainerHeaderBytes || data == nullptr)
    return Reject(ContainerError::kTruncated, error, std::to_string(size) + " bytes, header needs 52");
  if (std::memcmp(data, kMagic, 4) != 0) return Reject(ContainerError::kBadMagic, error, "not a V2VB bitstream");
  // The header checksum first: every later field is then known to be what the sender wrote.
  if (Get32(data + 48) != Crc32c(data, 48)) return Reject(ContainerError::kHeaderCrc, error, "header checksum mismatch");
  if (data[4] != kContainerVersion)
    return Reject(ContainerError::kUnsupportedVersion, error, "version " + std::to_string(data[4]) + ", this build reads 1");
  if (!IsKnownCodec(data[5])) return Reject(ContainerError::kUnknownCodec, error, "codec id " + std::to_string(data[5]));
  if (Get16(data + 6) != 0) return Reject(ContainerError::kBadFlags, error, "flags must be 0 in version 1");
  ContainerView v;
  v.header.codec = static_cast<CodecId>(data[5]);
  v.header.tensor = GetShape(data + 8);
  if (!ShapeOk(v.header.tensor)) return Reject(ContainerError::kBadShape, error, "tensor shape empty or too large");
  const int n_latents = data[14], n_sections = data[15];
  if (n_latents > kMaxLatents) return Reject(ContainerError::kBadShape, error, std::to_string(n_latents) + " latent shapes");
  for (int i = 0; i < kMaxLatents; ++i) {
    const Shape3 s = GetShape(data + 16 + 6 * i);
    if (i < n_latents) {
      if (!ShapeOk(s)) return Reject(ContainerError::kBadShape, error, "latent shape empty or too large");
      v.header.latents.push_back(s);
    } else if (s.Elements() != 0 || s.c || s.h || s.w) {
      return Reject(ContainerError::kBadShape, error, "unused latent shape is not zero");
    }
  }
  if (n_sections < 1 || n_sections > kMaxSections)
    return Reject(ContainerError::kBadSectionCount, error, std::to_string(n_sections) + " sections");
  uint64_t sum = 0;
  for (int i = 0; i < kMaxSections; ++i) {
    const uint32_t len = Get32(data + 28 + 4 * i);
    if (i < n_sections) {
      v.header.section_lengths.push_back(len);
      sum += len;
    } else if (len != 0) {
      return Reject(ContainerError::kSectionLengthMismatch, error, "unused section length is not zero");
    }
  }
  if (sum != size - kContainerHeaderBytes)
    return Reject(ContainerError::kSectionLengthMismatch, error,
                  "sections claim " + std::to_string(sum) + " bytes, message carries " + std::to_string(size - kContainerHeaderBytes));
  if (Get32(data + 44) != Crc32c(data + kContainerHeaderBytes, size - kContainerHeaderBytes))
    return Reject(ContainerError::kPayloadCrc, error, "payload checksum mismatch");
  size_t p = kContainerHeaderBytes;
  for (uint32_t len : v.header.section_lengths) {
    v.sections.push_back(data + p);
    p += len;
  }
  return v;
}

std::string DescribeContainer(const ContainerView& c, size_t total_bytes) {
  char buf[256];
  std::string s;
  const ContainerHeader& h = c.header;
  std::snprintf(buf, sizeof(buf), "V2VB version %d, codec %d (%s), %zu bytes\n", kContainerVersion,
                static_cast<int>(h.codec), CodecName(h.codec), total_bytes);
  s += buf;
  std::snprintf(buf, sizeof(buf), "tensor     %d x %d x %d (%lld elements, %lld bytes as float32)\n", h.tensor.c, h.tensor.h,
                h.tensor.w, static_cast<long long>(h.tensor.Elements()), static_cast<long long>(h.tensor.Elements() * 4));
  s += buf;
  for (size_t i = 0; i < h.latents.size(); ++i) {
    std::snprintf(buf, sizeof(buf), "latent %zu   %d x %d x %d\n", i, h.latents[i].c, h.latents[i].h, h.latents[i].w);
    s += buf;
  }
  for (size_t i = 0; i < h.section_lengths.size(); ++i) {
    std::snprintf(buf, sizeof(buf), "section %zu  %u bytes\n", i, h.section_lengths[i]);
    s += buf;
  }
  const double bits = 8.0 * static_cast<double>(total_bytes);
  std::snprintf(buf, sizeof(buf), "rate       %.4f bits per tensor element, ratio %.1fx vs float32\n",
                bits / static_cast<double>(h.tensor.Elements()),
                static_cast<double>(h.tensor.Elements() * 4) / static_cast<double>(total_bytes));
  s += buf;
  return s;
}

}  // namespace v2v::compression
