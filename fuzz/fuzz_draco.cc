// Draco LiDAR decoding: container level (resealed) and raw Draco buffers.
#include "compression/draco_lidar_codec.h"
#include "fuzz/fuzz_target.h"
#include "fuzz/reseal.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace v2v::compression;
  if (size < 3) return 0;
  const uint32_t expected = 1u + (static_cast<uint32_t>(data[1]) << 4);
  if (data[0] & 1) {
    std::vector<uint8_t> b(data + 2, data + size);
    v2v::fuzz::ResealContainer(b);
    auto r = DecodeLidarDraco(b.data(), b.size());
    (void)r;
  } else {
    auto r = DecodeDracoBuffer(data + 2, size - 2, expected);
    if (r.ok() && r->size() != expected) __builtin_trap();
  }
  return 0;
}
