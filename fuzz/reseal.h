// Fuzz helper: recomputes a container's checksums so mutated inputs reach the decoders behind
// the CRC checks (a malicious sender can always send a valid checksum).
#pragma once

#include <cstdint>
#include <vector>

#include "compression/bitstream_container.h"
#include "core/crc32c.h"

namespace v2v::fuzz {

inline void ResealContainer(std::vector<uint8_t>& b) {
  if (b.size() < compression::kContainerHeaderBytes) return;
  auto put = [&](size_t at, uint32_t v) {
    for (int i = 0; i < 4; ++i) b[at + i] = static_cast<uint8_t>(v >> (8 * i));
  };
  put(44, Crc32c(b.data() + compression::kContainerHeaderBytes, b.size() - compression::kContainerHeaderBytes));
  put(48, Crc32c(b.data(), 48));
}

}  // namespace v2v::fuzz
