#include "mcap/mcap_reader.h"

#include <zlib.h>
#include <zstd.h>

#include <cstring>

#include "core/atomic_file.h"
#include "mcap/mcap_bytes.h"

namespace v2v::mcap {
namespace {

uint32_t Crc32(const uint8_t* data, size_t n) {
  return static_cast<uint32_t>(crc32(0, data, static_cast<uInt>(n)));
}

Status Bad(size_t offset, const std::string& why) {
  return DataLossError("mcap: malformed at byte " + std::to_string(offset) + ": " + why);
}

class Parser {
 public:
  Parser(const uint8_t* data, size_t size, const ReadLimits& limits) : base_(data), size_(size), limits_(limits) {}

  StatusOr<McapFile> Run() {
    if (size_ < sizeof(kMagic) || std::memcmp(base_, kMagic, sizeof(kMagic)) != 0)
      return DataLossError("mcap: not an MCAP file (no leading magic)");
    Cursor c(base_ + sizeof(kMagic), size_ - sizeof(kMagic));
    bool first = true, data_end = false;
    while (!data_end) {
      const size_t at = Offset(c);
      uint8_t op = 0;
      uint64_t len = 0;
      if (c.left() == 0) return Truncated(at, "the data section ends without a Data End record");
      if (!c.Int(&op) || !c.Int(&len)) return Truncated(at, "a record header is cut");
      if (len > c.left()) return Truncated(at, "a record claims " + std::to_string(len) + " bytes, " + std::to_string(c.left()) + " are left");
      Cursor content(c.here(), static_cast<size_t>(len));
      c.Skip(static_cast<size_t>(len));
      if (first) {
        if (op != static_cast<uint8_t>(Op::kHeader)) return Bad(at, "the first record is not a Header");
        if (!content.String(&file_.profile) || !content.String(&file_.library)) return Bad(at, "Header fields cut");
        first = false;
        continue;
      }
      switch (static_cast<Op>(op)) {
        case Op::kChunk:
          V2V_RETURN_IF_ERROR(Chunk(content, at));
          break;
        case Op::kDataEnd: {
          uint32_t crc = 0;
          if (!content.Int(&crc)) return Bad(at, "Data End fields cut");
          if (crc != 0 && crc != Crc32(base_, at)) return Bad(at, "the data section's CRC-32 does not match (the file was altered)");
          data_end = true;
          break;
        }
        case Op::kHeader:
        case Op::kFooter:
          return Bad(at, "a Header or Footer inside the data section");
        default:
          V2V_RETURN_IF_ERROR(Record(op, content, at, /*in_chunk=*/false));
      }
    }
    // Summary and summary offsets, up to the footer.
    for (;;) {
      const size_t at = Offset(c);
      uint8_t op = 0;
      uint64_t len = 0;
      if (!c.Int(&op) || !c.Int(&len) || len > c.left()) return Truncated(at, "the summary is cut before the Footer");
      Cursor content(c.here(), static_cast<size_t>(len));
      c.Skip(static_cast<size_t>(len));
      if (op == static_cast<uint8_t>(Op::kFooter)) {
        uint64_t summary_start = 0, offsets_start = 0;
        uint32_t crc = 0;
        if (!content.Int(&summary_start) || !content.Int(&offsets_start) || !content.Int(&crc)) return Bad(at, "Footer fields cut");
        const size_t crc_end = at + 1 + 8 + 8 + 8;
        if (crc != 0 && (summary_start > crc_end || crc != Crc32(base_ + summary_start, crc_end - summary_start)))
          return Bad(at, "the summary's CRC-32 does not match (the file was altered)");
        if (c.left() != sizeof(kMagic) || std::memcmp(c.here(), kMagic, sizeof(kMagic)) != 0)
          return Bad(Offset(c), "no trailing magic right after the Footer");
        break;
      }
      if (op == static_cast<uint8_t>(Op::kStatistics)) {
        V2V_RETURN_IF_ERROR(Stats(content, at));
      } else if (op == static_cast<uint8_t>(Op::kSchema) || op == static_cast<uint8_t>(Op::kChannel)) {
        V2V_RETURN_IF_ERROR(Record(op, content, at, false));  // copies: checked against the data section's
      }
    }
    if (file_.has_statistics && file_.statistics.message_count != file_.messages.size())
      return DataLossError("mcap: the statistics count " + std::to_string(file_.statistics.message_count) + " messages, the file holds " +
                           std::to_string(file_.messages.size()));
    return std::move(file_);
  }

 private:
  size_t Offset(const Cursor& c) const { return static_cast<size_t>(c.here() - base_); }

  StatusOr<McapFile> Truncated(size_t at, const std::string& why) {
    file_.truncated = true;
    file_.truncation = "truncated at byte " + std::to_string(at) + " of " + std::to_string(size_) + ": " + why;
    return std::move(file_);
  }

  Status Chunk(Cursor& c, size_t at) {
    uint64_t start = 0, end = 0, uncompressed = 0, compressed = 0;
    uint32_t crc = 0;
    std::string compression;
    if (!c.Int(&start) || !c.Int(&end) || !c.Int(&uncompressed) || !c.Int(&crc) || !c.String(&compression) || !c.Int(&compressed) ||
        compressed > c.left())
      return Bad(at, "Chunk fields cut");
    if (uncompressed > limits_.max_chunk_bytes) return Bad(at, "a chunk of " + std::to_string(uncompressed) + " bytes exceeds the limit");
    std::string records;
    if (compression.empty()) {
      if (compressed != uncompressed) return Bad(at, "an uncompressed chunk's sizes differ");
      c.Bytes(static_cast<size_t>(compressed), &records);
    } else if (compression == "zstd") {
      records.resize(static_cast<size_t>(uncompressed));
      const size_t n = ZSTD_decompress(records.data(), records.size(), c.here(), static_cast<size_t>(compressed));
      if (ZSTD_isError(n) || n != uncompressed) return Bad(at, "a zstd chunk does not decompress to its size");
    } else {
      return Bad(at, "chunk compression '" + compression + "' is not supported (zstd or none)");
    }
    if (crc != 0 && crc != Crc32(reinterpret_cast<const uint8_t*>(records.data()), records.size()))
      return Bad(at, "a chunk's CRC-32 does not match its records");
    ++file_.chunks;
    Cursor r(reinterpret_cast<const uint8_t*>(records.data()), records.size());
    while (r.left() > 0) {
      uint8_t op = 0;
      uint64_t len = 0;
      if (!r.Int(&op) || !r.Int(&len) || len > r.left()) return Bad(at, "a record inside a chunk is cut");
      Cursor content(r.here(), static_cast<size_t>(len));
      r.Skip(static_cast<size_t>(len));
      V2V_RETURN_IF_ERROR(Record(op, content, at, true));
    }
    return Status::Ok();
  }

  Status Record(uint8_t op, Cursor& c, size_t at, bool in_chunk) {
    switch (static_cast<Op>(op)) {
      case Op::kSchema: {
        Schema s;
        if (!c.Int(&s.id) || !c.String(&s.name) || !c.String(&s.encoding) || !c.String(&s.data)) return Bad(at, "Schema fields cut");
        if (s.id == 0) return Status::Ok();  // invalid by the spec: ignored
        auto [it, fresh] = file_.schemas.emplace(s.id, s);
        if (!fresh && (it->second.name != s.name || it->second.encoding != s.encoding || it->second.data != s.data))
          return Bad(at, "two different schemas with id " + std::to_string(s.id));
        return Status::Ok();
      }
      case Op::kChannel: {
        Channel ch;
        if (!c.Int(&ch.id) || !c.Int(&ch.schema_id) || !c.String(&ch.topic) || !c.String(&ch.message_encoding) ||
            !c.StringMap(&ch.metadata))
          return Bad(at, "Channel fields cut");
        if (ch.schema_id != 0 && !file_.schemas.count(ch.schema_id))
          return Bad(at, "channel " + std::to_string(ch.id) + " names schema " + std::to_string(ch.schema_id) + ", not defined before it");
        auto [it, fresh] = file_.channels.emplace(ch.id, ch);
        if (!fresh && (it->second.topic != ch.topic || it->second.schema_id != ch.schema_id ||
                       it->second.message_encoding != ch.message_encoding))
          return Bad(at, "two different channels with id " + std::to_string(ch.id));
        return Status::Ok();
      }
      case Op::kMessage: {
        Message m;
        if (!c.Int(&m.channel_id) || !c.Int(&m.sequence) || !c.Int(&m.log_time) || !c.Int(&m.publish_time))
          return Bad(at, "Message fields cut");
        if (!file_.channels.count(m.channel_id)) return Bad(at, "a message on channel " + std::to_string(m.channel_id) + ", not defined before it");
        total_ += c.left();
        if (total_ > limits_.max_total_bytes) return Bad(at, "messages exceed the total size limit");
        c.Bytes(c.left(), &m.data);
        file_.messages.push_back(std::move(m));
        return Status::Ok();
      }
      default:
        (void)in_chunk;
        return Status::Ok();  // indexes, attachments, metadata, private records: not needed for a linear read
    }
  }

  Status Stats(Cursor& c, size_t at) {
    Statistics& s = file_.statistics;
    uint32_t attachments = 0, metadata = 0, counts_len = 0;
    if (!c.Int(&s.message_count) || !c.Int(&s.schema_count) || !c.Int(&s.channel_count) || !c.Int(&attachments) ||
        !c.Int(&metadata) || !c.Int(&s.chunk_count) || !c.Int(&s.message_start_time) || !c.Int(&s.message_end_time) ||
        !c.Int(&counts_len) || counts_len > c.left() || counts_len % 10 != 0)
      return Bad(at, "Statistics fields cut");
    for (uint32_t i = 0; i < counts_len / 10; ++i) {
      uint16_t ch = 0;
      uint64_t n = 0;
      c.Int(&ch), c.Int(&n);
      s.channel_message_counts[ch] = n;
    }
    file_.has_statistics = true;
    return Status::Ok();
  }

  const uint8_t* base_;
  size_t size_;
  ReadLimits limits_;
  McapFile file_;
  uint64_t total_ = 0;
};

}  // namespace

StatusOr<McapFile> ParseMcap(const uint8_t* data, size_t size, const ReadLimits& limits) {
  return Parser(data, size, limits).Run();
}

StatusOr<McapFile> ReadMcap(const std::string& path, const ReadLimits& limits) {
  V2V_ASSIGN_OR_RETURN(const std::string bytes, ReadFile(path));
  return ParseMcap(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size(), limits);
}

}  // namespace v2v::mcap
