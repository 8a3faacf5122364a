// The versioned bitstream container every coded message travels in, so a receiver can
// validate a message (size, version, codec, shapes, checksums) before any decoder sees it.
//
// Byte layout, version 1, all integers little-endian (docs/compression.md repeats it):
//   off  size  field
//     0     4  magic "V2VB"
//     4     1  version (1)
//     5     1  codec id (CodecId; frozen wire values)
//     6     2  flags (must be 0 in version 1)
//     8     6  tensor shape C, H, W (uint16 each; the decoded tensor)
//    14     1  number of latent shapes (0..2)
//    15     1  number of sections (1..4)
//    16    12  latent shapes, 2 x (C, H, W) uint16 (unused ones are zero)
//    28    16  section lengths, 4 x uint32 (unused ones are zero)
//    44     4  CRC-32C of the section bytes
//    48     4  CRC-32C of header bytes 0..47
//    52     .  sections, back to back; their lengths sum to the rest of the message
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/status.h"

namespace v2v::compression {

// Frozen wire values: never renumber, only append. Feature codecs match
// runtime::FeatureCodecId; LiDAR codecs start at 16.
enum class CodecId : uint8_t {
  kRawFloat32 = 0,
  kQuantZstd = 1,
  kLearnedHyperprior = 2,
  kLearnedSparse = 3,  // the learned codec's rate-targeted form (compression/learned/learned_codec.h)
  kDracoLidar = 16,
};
bool IsKnownCodec(uint8_t id);
const char* CodecName(CodecId id);

inline constexpr size_t kContainerHeaderBytes = 52;
inline constexpr uint8_t kContainerVersion = 1;
inline constexpr int kMaxSections = 4;
inline constexpr int kMaxLatents = 2;
inline constexpr size_t kMaxContainerBytes = 16u << 20;  // far above any real message
inline constexpr int64_t kMaxTensorElements = 1 << 24;

struct Shape3 {
  uint16_t c = 0, h = 0, w = 0;
  int64_t Elements() const { return static_cast<int64_t>(c) * h * w; }
  bool operator==(const Shape3& o) const { return c == o.c && h == o.h && w == o.w; }
};

// Why a container was rejected; counted by receivers. Frozen values, append only.
enum class ContainerError : uint8_t {
  kNone = 0,
  kTruncated = 1,
  kBadMagic = 2,
  kUnsupportedVersion = 3,
  kUnknownCodec = 4,
  kBadFlags = 5,
  kBadShape = 6,
  kBadSectionCount = 7,
  kSectionLengthMismatch = 8,
  kHeaderCrc = 9,
  kPayloadCrc = 10,
  kOversized = 11,
};
const char* ContainerErrorName(ContainerError e);
inline constexpr int kNumContainerErrors = 12;

struct ContainerHeader {
  CodecId codec = CodecId::kRawFloat32;
  Shape3 tensor;
  std::vector<Shape3> latents;
  std::vector<uint32_t> section_lengths;
};

// A parsed container: header plus views of its sections (pointing into the input buffer).
struct ContainerView {
  ContainerHeader header;
  std::vector<const uint8_t*> sections;
};

// Builds a container from a header (section lengths are taken from `sections`).
StatusOr<std::vector<uint8_t>> WriteContainer(CodecId codec, Shape3 tensor, const std::vector<Shape3>& latents,
                                              const std::vector<std::vector<uint8_t>>& sections);

// Validates everything the layout promises; `error` (optional) receives the reason.
StatusOr<ContainerView> ParseContainer(const uint8_t* data, size_t size, ContainerError* error = nullptr);

// Human-readable description for `v2v inspect`.
std::string DescribeContainer(const ContainerView& c, size_t total_bytes);

}  // namespace v2v::compression
