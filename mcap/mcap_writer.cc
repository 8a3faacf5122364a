#include "mcap/mcap_writer.h"

#include <zlib.h>
#include <zstd.h>

#include <algorithm>
#include <tuple>

#include "mcap/mcap_bytes.h"

namespace v2v::mcap {
namespace {

uint8_t O(Op op) { return static_cast<uint8_t>(op); }

std::string SchemaRecord(const Schema& s) {
  std::string c;
  PutInt<uint16_t>(c, s.id);
  PutString(c, s.name);
  PutString(c, s.encoding);
  PutString(c, s.data);  // uint32 length-prefixed bytes: the same layout
  std::string r;
  PutRecord(r, O(Op::kSchema), c);
  return r;
}

std::string ChannelRecord(const Channel& ch) {
  std::string c;
  PutInt<uint16_t>(c, ch.id);
  PutInt<uint16_t>(c, ch.schema_id);
  PutString(c, ch.topic);
  PutString(c, ch.message_encoding);
  std::string m;
  for (const auto& [k, v] : ch.metadata) PutString(m, k), PutString(m, v);
  PutString(c, m);
  std::string r;
  PutRecord(r, O(Op::kChannel), c);
  return r;
}

uint32_t Crc32(uint32_t crc, const void* data, size_t n) {
  return static_cast<uint32_t>(crc32(crc, static_cast<const Bytef*>(data), static_cast<uInt>(n)));
}

}  // namespace

StatusOr<std::unique_ptr<McapWriter>> McapWriter::Open(const std::string& path, const WriterOptions& options) {
  if (options.chunk_bytes == 0) return InvalidArgumentError("mcap: chunk_bytes must be > 0");
  std::unique_ptr<McapWriter> w(new McapWriter());
  w->o_ = options;
  w->path_ = path;
  w->file_ = std::fopen(path.c_str(), "wb");
  if (w->file_ == nullptr) return IoError("mcap: cannot create " + path);
  std::string head(reinterpret_cast<const char*>(kMagic), sizeof(kMagic));
  std::string c;
  PutString(c, options.profile);
  PutString(c, options.library);
  PutRecord(head, O(Op::kHeader), c);
  V2V_RETURN_IF_ERROR(w->Emit(head));
  return w;
}

McapWriter::~McapWriter() {
  if (!closed_) (void)Close();
}

Status McapWriter::Emit(const std::string& bytes) {
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size()) return IoError("mcap: write to " + path_ + " failed");
  data_crc_ = Crc32(data_crc_, bytes.data(), bytes.size());
  offset_ += bytes.size();
  return Status::Ok();
}

StatusOr<uint16_t> McapWriter::AddSchema(const std::string& name, const std::string& encoding, const std::string& data) {
  if (closed_) return FailedPreconditionError("mcap: writer closed");
  if (schemas_.size() >= 65535) return OutOfRangeError("mcap: too many schemas");
  Schema s{static_cast<uint16_t>(schemas_.size() + 1), name, encoding, data};
  schemas_.push_back(s);
  chunk_ += SchemaRecord(s);
  ++stats_.schema_count;
  return s.id;
}

StatusOr<uint16_t> McapWriter::AddChannel(uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                                          const std::map<std::string, std::string>& metadata) {
  if (closed_) return FailedPreconditionError("mcap: writer closed");
  if (schema_id > schemas_.size()) return InvalidArgumentError("mcap: no schema " + std::to_string(schema_id));
  if (channels_.size() >= 65535) return OutOfRangeError("mcap: too many channels");
  Channel ch{static_cast<uint16_t>(channels_.size()), schema_id, topic, message_encoding, metadata};
  channels_.push_back(ch);
  chunk_ += ChannelRecord(ch);
  ++stats_.channel_count;
  return ch.id;
}

Status McapWriter::Write(uint16_t channel_id, uint32_t sequence, uint64_t log_time, uint64_t publish_time, const void* data,
                         size_t size) {
  if (closed_) return FailedPreconditionError("mcap: writer closed");
  if (channel_id >= channels_.size()) return InvalidArgumentError("mcap: no channel " + std::to_string(channel_id));
  chunk_index_[channel_id].emplace_back(log_time, chunk_.size());
  std::string c;
  PutInt<uint16_t>(c, channel_id);
  PutInt<uint32_t>(c, sequence);
  PutInt<uint64_t>(c, log_time);
  PutInt<uint64_t>(c, publish_time);
  c.append(static_cast<const char*>(data), size);
  PutRecord(chunk_, O(Op::kMessage), c);
  if (!chunk_has_messages_) chunk_start_ = chunk_end_ = log_time, chunk_has_messages_ = true;
  chunk_start_ = std::min(chunk_start_, log_time);
  chunk_end_ = std::max(chunk_end_, log_time);
  if (stats_.message_count == 0) stats_.message_start_time = stats_.message_end_time = log_time;
  stats_.message_start_time = std::min(stats_.message_start_time, log_time);
  stats_.message_end_time = std::max(stats_.message_end_time, log_time);
  ++stats_.message_count;
  ++stats_.channel_message_counts[channel_id];
  if (chunk_.size() >= o_.chunk_bytes) return FlushChunk();
  return Status::Ok();
}

Status McapWriter::FlushChunk() {
  if (chunk_.empty()) return Status::Ok();
  std::string records;
  std::string compression;
  if (o_.compression == Compression::kZstd) {
    compression = "zstd";
    records.resize(ZSTD_compressBound(chunk_.size()));
    const size_t n = ZSTD_compress(records.data(), records.size(), chunk_.data(), chunk_.size(), o_.zstd_level);
    if (ZSTD_isError(n)) return InternalError(std::string("mcap: zstd: ") + ZSTD_getErrorName(n));
    records.resize(n);
  } else {
    records = chunk_;
  }
  std::string c;
  PutInt<uint64_t>(c, chunk_has_messages_ ? chunk_start_ : 0);
  PutInt<uint64_t>(c, chunk_has_messages_ ? chunk_end_ : 0);
  PutInt<uint64_t>(c, chunk_.size());
  PutInt<uint32_t>(c, Crc32(0, chunk_.data(), chunk_.size()));
  PutString(c, compression);
  PutInt<uint64_t>(c, records.size());
  c += records;
  std::string chunk_record;
  PutRecord(chunk_record, O(Op::kChunk), c);
  ChunkIndexEntry e{chunk_has_messages_ ? chunk_start_ : 0, chunk_has_messages_ ? chunk_end_ : 0, offset_, chunk_record.size(),
                    {}, 0, records.size(), chunk_.size()};
  V2V_RETURN_IF_ERROR(Emit(chunk_record));
  std::string indexes;
  for (const auto& [channel, entries] : chunk_index_) {
    e.message_index_offsets[channel] = offset_ + indexes.size();
    std::string mi, arr;
    PutInt<uint16_t>(mi, channel);
    for (const auto& [t, off] : entries) PutInt<uint64_t>(arr, t), PutInt<uint64_t>(arr, off);
    PutString(mi, arr);
    PutRecord(indexes, O(Op::kMessageIndex), mi);
  }
  e.message_index_length = indexes.size();
  V2V_RETURN_IF_ERROR(Emit(indexes));
  chunk_indexes_.push_back(std::move(e));
  ++stats_.chunk_count;
  // Whole chunks reach the file as they are made: a process killed later leaves them readable.
  if (std::fflush(file_) != 0) return IoError("mcap: write to " + path_ + " failed");
  chunk_.clear();
  chunk_index_.clear();
  chunk_has_messages_ = false;
  return Status::Ok();
}

Status McapWriter::Close() {
  if (closed_) return Status::Ok();
  closed_ = true;
  if (file_ == nullptr) return IoError("mcap: " + path_ + " was never opened");
  Status st = FlushChunk();
  if (st.ok()) {
    std::string data_end, c;
    PutInt<uint32_t>(c, data_crc_);
    PutRecord(data_end, O(Op::kDataEnd), c);
    st = Emit(data_end);
  }
  if (st.ok()) {
    // Summary: groups of one opcode each, then their offsets, then the footer.
    const uint64_t summary_start = offset_;
    std::string summary;
    std::vector<std::tuple<uint8_t, uint64_t, uint64_t>> groups;
    auto group = [&](Op op, const std::string& bytes) {
      if (bytes.empty()) return;
      groups.emplace_back(O(op), summary_start + summary.size(), bytes.size());
      summary += bytes;
    };
    std::string g;
    for (const Schema& s : schemas_) g += SchemaRecord(s);
    group(Op::kSchema, g);
    g.clear();
    for (const Channel& ch : channels_) g += ChannelRecord(ch);
    group(Op::kChannel, g);
    std::string sc;
    PutInt<uint64_t>(sc, stats_.message_count);
    PutInt<uint16_t>(sc, stats_.schema_count);
    PutInt<uint32_t>(sc, stats_.channel_count);
    PutInt<uint32_t>(sc, 0);  // attachments
    PutInt<uint32_t>(sc, 0);  // metadata
    PutInt<uint32_t>(sc, stats_.chunk_count);
    PutInt<uint64_t>(sc, stats_.message_start_time);
    PutInt<uint64_t>(sc, stats_.message_end_time);
    std::string counts;
    for (const auto& [ch, n] : stats_.channel_message_counts) PutInt<uint16_t>(counts, ch), PutInt<uint64_t>(counts, n);
    PutString(sc, counts);
    g.clear();
    PutRecord(g, O(Op::kStatistics), sc);
    group(Op::kStatistics, g);
    g.clear();
    for (const ChunkIndexEntry& e : chunk_indexes_) {
      std::string ci, offsets;
      PutInt<uint64_t>(ci, e.start_time);
      PutInt<uint64_t>(ci, e.end_time);
      PutInt<uint64_t>(ci, e.offset);
      PutInt<uint64_t>(ci, e.length);
      for (const auto& [ch, off] : e.message_index_offsets) PutInt<uint16_t>(offsets, ch), PutInt<uint64_t>(offsets, off);
      PutString(ci, offsets);
      PutInt<uint64_t>(ci, e.message_index_length);
      PutString(ci, o_.compression == Compression::kZstd ? "zstd" : "");
      PutInt<uint64_t>(ci, e.compressed_size);
      PutInt<uint64_t>(ci, e.uncompressed_size);
      PutRecord(g, O(Op::kChunkIndex), ci);
    }
    group(Op::kChunkIndex, g);
    const uint64_t offsets_start = summary_start + summary.size();
    std::string offsets;
    for (const auto& [op, start, length] : groups) {
      std::string so;
      so.push_back(static_cast<char>(op));
      PutInt<uint64_t>(so, start);
      PutInt<uint64_t>(so, length);
      PutRecord(offsets, O(Op::kSummaryOffset), so);
    }
    std::string footer;
    footer.push_back(static_cast<char>(O(Op::kFooter)));
    PutInt<uint64_t>(footer, 8 + 8 + 4);
    PutInt<uint64_t>(footer, summary.empty() ? 0 : summary_start);
    PutInt<uint64_t>(footer, offsets.empty() ? 0 : offsets_start);
    // CRC of the summary and offset sections and the footer up to this field.
    std::string covered = summary + offsets + footer;
    PutInt<uint32_t>(footer, Crc32(0, covered.data(), covered.size()));
    std::string tail = summary + offsets + footer;
    tail.append(reinterpret_cast<const char*>(kMagic), sizeof(kMagic));
    st = Emit(tail);
  }
  if (std::fclose(file_) != 0 && st.ok()) st = IoError("mcap: closing " + path_ + " failed");
  file_ = nullptr;
  return st;
}

}  // namespace v2v::mcap
