#include "core/crc32c.h"

#include <boost/crc.hpp>

namespace v2v {

uint32_t Crc32c(const uint8_t* data, size_t size) {
  boost::crc_optimal<32, 0x1EDC6F41, 0xFFFFFFFF, 0xFFFFFFFF, true, true> crc;
  crc.process_bytes(data, size);
  return crc.checksum();
}

}  // namespace v2v
