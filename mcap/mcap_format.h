// MCAP (mcap.dev/spec, major version 0): the records v2v writes and reads. MCAP is the
// robotics container for timestamped pub/sub messages that Foxglove opens and ROS 2 records
// bags in. Debian packages no MCAP C++ library, so the container is written here against the
// specification (mcap_writer.h, mcap_reader.h); the records' payloads (CDR samples, Foxglove
// JSON) are the callers'.
//
// Layout written: magic, Header, data section (chunks of Schema / Channel / Message records,
// each followed by its Message Index records), Data End (CRC-32 of the data section), summary
// section (Schemas, Channels, Statistics, Chunk Indexes, grouped by opcode), Summary Offsets,
// Footer (CRC-32 of the summary), magic. All integers little-endian.
#pragma once

#include <cstdint>
#include <map>
#include <string>

namespace v2v::mcap {

inline constexpr uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};

// Record opcodes (frozen by the specification).
enum class Op : uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kAttachment = 0x09,
  kAttachmentIndex = 0x0A,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

struct Schema {
  uint16_t id = 0;        // > 0
  std::string name;       // e.g. v2v::FeatureFrame, foxglove.SceneUpdate
  std::string encoding;   // omgidl, jsonschema, ros2msg, ...
  std::string data;       // the schema text
};

struct Channel {
  uint16_t id = 0;
  uint16_t schema_id = 0;        // 0: none
  std::string topic;
  std::string message_encoding;  // cdr, json, ...
  std::map<std::string, std::string> metadata;
};

struct Message {
  uint16_t channel_id = 0;
  uint32_t sequence = 0;
  uint64_t log_time = 0;      // ns
  uint64_t publish_time = 0;  // ns
  std::string data;
};

struct Statistics {
  uint64_t message_count = 0;
  uint16_t schema_count = 0;
  uint32_t channel_count = 0, chunk_count = 0;
  uint64_t message_start_time = 0, message_end_time = 0;
  std::map<uint16_t, uint64_t> channel_message_counts;
};

}  // namespace v2v::mcap
