// Reading an MCAP file (mcap_format.h) linearly, checking everything: magic at both ends,
// every record's length against what is left, each chunk's size and CRC-32 after
// decompression, the Data End CRC of the data section, the Footer's CRC of the summary, and
// that every message names a channel defined before it. Files from other writers (lz4 chunks
// excepted: not supported here), unchunked messages and unknown records (skipped) are read.
//
// A truncated file (a recorder killed mid-run) is reported as such, with the messages of every
// whole chunk before the cut still returned (`truncated`), so a partial recording is usable.
// Anything else malformed is a DataLoss error naming the offset; nothing crashes on bad bytes
// (fuzz/fuzz_mcap.cc).
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "core/status.h"
#include "mcap/mcap_format.h"

namespace v2v::mcap {

struct ReadLimits {
  uint64_t max_chunk_bytes = 256ull << 20;    // uncompressed, per chunk
  uint64_t max_total_bytes = 4ull << 30;      // uncompressed messages, in all
};

struct McapFile {
  std::string profile, library;
  std::map<uint16_t, Schema> schemas;
  std::map<uint16_t, Channel> channels;
  std::vector<Message> messages;  // in file order
  bool has_statistics = false;
  Statistics statistics;          // the summary's, if any
  uint32_t chunks = 0;
  bool truncated = false;         // no Data End / Footer: a cut file; `messages` holds the whole chunks
  std::string truncation;         // where and why it stops
};

StatusOr<McapFile> ParseMcap(const uint8_t* data, size_t size, const ReadLimits& limits = {});
StatusOr<McapFile> ReadMcap(const std::string& path, const ReadLimits& limits = {});

}  // namespace v2v::mcap
