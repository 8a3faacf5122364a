// The MCAP reader (mcap/mcap_reader.h) on arbitrary bytes: every outcome is an error or a
// parse whose messages all name defined channels; nothing reads out of bounds.
#include "fuzz/fuzz_target.h"
#include "mcap/mcap_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  v2v::mcap::ReadLimits limits;
  limits.max_chunk_bytes = 16 << 20;  // decompression is bounded: an input cannot ask for more
  limits.max_total_bytes = 64 << 20;
  auto f = v2v::mcap::ParseMcap(data, size, limits);
  if (!f.ok()) return 0;
  for (const v2v::mcap::Message& m : f->messages)
    if (!f->channels.count(m.channel_id)) __builtin_trap();
  for (const auto& [id, ch] : f->channels)
    if (ch.schema_id != 0 && !f->schemas.count(ch.schema_id)) __builtin_trap();
  return 0;
}
