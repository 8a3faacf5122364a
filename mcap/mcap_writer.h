// McapWriter: a chunked, indexed MCAP file (mcap_format.h), written as messages come. Records
// go into a chunk buffer; a full chunk (chunk_bytes uncompressed) is compressed (zstd, or
// stored), CRC'd and written with its Message Index records. Close() writes the last chunk,
// Data End, the summary (Schemas, Channels, Statistics, Chunk Indexes), Summary Offsets and
// the Footer. A file not closed (a killed process) ends after its last whole chunk: its
// messages stay readable by a linear reader, which reports the missing footer.
//
// Not thread-safe: one writer per thread (a node writes its own file).
#pragma once

#include <cstdint>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/status.h"
#include "mcap/mcap_format.h"

namespace v2v::mcap {

enum class Compression { kNone, kZstd };

struct WriterOptions {
  std::string profile;               // "" or a well-known profile (ros2, ...)
  std::string library = "v2v";
  Compression compression = Compression::kZstd;
  size_t chunk_bytes = 1 << 20;      // uncompressed records per chunk
  int zstd_level = 3;
};

class McapWriter {
 public:
  // Creates (truncates) `path`; writes magic and Header.
  static StatusOr<std::unique_ptr<McapWriter>> Open(const std::string& path, const WriterOptions& options = {});
  ~McapWriter();  // Close() if not closed (errors dropped: call Close() to see them)

  // Ids are assigned in order from 1 (schemas) and 0 (channels).
  StatusOr<uint16_t> AddSchema(const std::string& name, const std::string& encoding, const std::string& data);
  StatusOr<uint16_t> AddChannel(uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                                const std::map<std::string, std::string>& metadata = {});
  Status Write(uint16_t channel_id, uint32_t sequence, uint64_t log_time, uint64_t publish_time, const void* data, size_t size);
  Status Write(const Message& m) { return Write(m.channel_id, m.sequence, m.log_time, m.publish_time, m.data.data(), m.data.size()); }
  // Ends the open chunk now (a record that must reach the disk, e.g. a run's description).
  Status Flush() { return FlushChunk(); }
  Status Close();

  const Statistics& statistics() const { return stats_; }

 private:
  McapWriter() = default;
  struct ChunkIndexEntry {
    uint64_t start_time, end_time, offset, length;
    std::map<uint16_t, uint64_t> message_index_offsets;
    uint64_t message_index_length, compressed_size, uncompressed_size;
  };
  Status Emit(const std::string& bytes);  // to the file, through the data-section CRC
  Status FlushChunk();

  WriterOptions o_;
  std::FILE* file_ = nullptr;
  std::string path_;
  uint64_t offset_ = 0;
  uint32_t data_crc_ = 0;  // running CRC-32 state of everything written so far (data section)
  bool closed_ = false;
  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;
  std::string chunk_;  // uncompressed records of the open chunk
  uint64_t chunk_start_ = 0, chunk_end_ = 0;
  bool chunk_has_messages_ = false;
  std::map<uint16_t, std::vector<std::pair<uint64_t, uint64_t>>> chunk_index_;  // channel -> (log time, offset)
  std::vector<ChunkIndexEntry> chunk_indexes_;
  Statistics stats_;
};

}  // namespace v2v::mcap
