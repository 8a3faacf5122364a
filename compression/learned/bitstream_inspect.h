// `v2v inspect FILE`: a coded message's container header, sections and rate
// (compression/bitstream_container.h) and, for a learned message with its codec's weights,
// a summary of the decoded features and their CRC-32C — the digest outside decoders
// (tests/package/) must reproduce.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/status.h"

namespace v2v::compression {

struct BitstreamInspection {
  std::string text;  // the container's description, then the decoded summary if decoded
  Status decode;     // why the features were not decoded (weights that do not load or decode)
};
// `codec_weights` "" = the container only. Errors: not a container.
StatusOr<BitstreamInspection> InspectBitstream(const std::vector<uint8_t>& bytes, const std::string& codec_weights);

}  // namespace v2v::compression
