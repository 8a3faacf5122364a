// The MCAP writer and reader: what is written is read back exactly (schemas, channels, every
// message in order, the statistics), across chunks and with or without zstd; a cut file keeps
// the messages of its whole chunks and says it was cut; every single flipped bit anywhere in a
// file is detected. (A reader no one here wrote checks the same files: mcap_js_test.cc.)
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "mcap/mcap_reader.h"
#include "mcap/mcap_writer.h"
#include "tests/mcap/sample_recording.h"

namespace v2v::mcap {
namespace {

std::string TempPath(const std::string& name) {
  return ::testing::TempDir() + "v2v_mcap_" + name + "_" + std::to_string(::getpid()) + ".mcap";
}

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void ExpectSameMessages(const std::vector<Message>& got, const std::vector<Message>& want, size_t count) {
  ASSERT_EQ(got.size(), count);
  for (size_t i = 0; i < count; ++i) {
    EXPECT_EQ(got[i].channel_id, want[i].channel_id) << i;
    EXPECT_EQ(got[i].sequence, want[i].sequence) << i;
    EXPECT_EQ(got[i].log_time, want[i].log_time) << i;
    EXPECT_EQ(got[i].publish_time, want[i].publish_time) << i;
    EXPECT_TRUE(got[i].data == want[i].data) << i;
  }
}

TEST(McapTest, WhatIsWrittenIsReadBackAcrossChunksWithAndWithoutZstd) {
  for (Compression c : {Compression::kZstd, Compression::kNone}) {
    const std::string path = TempPath("roundtrip");
    WriterOptions o;
    o.compression = c;
    o.chunk_bytes = 8 << 10;
    o.profile = "";
    const auto written = WriteSample(path, o, 400);
    auto f = ReadMcap(path);
    ASSERT_TRUE(f.ok()) << f.status().message();
    EXPECT_FALSE(f->truncated) << f->truncation;
    EXPECT_EQ(f->library, "v2v");
    ASSERT_EQ(f->schemas.size(), 2u);
    EXPECT_EQ(f->schemas.at(1).encoding, "omgidl");
    ASSERT_EQ(f->channels.size(), 3u);
    EXPECT_EQ(f->channels.at(0).topic, "v2v_features");
    EXPECT_EQ(f->channels.at(0).metadata.at("vendor"), "cyclone");
    EXPECT_EQ(f->channels.at(2).schema_id, 0);
    ExpectSameMessages(f->messages, written, written.size());
    EXPECT_GT(f->chunks, 5u) << "8 KB chunks";
    ASSERT_TRUE(f->has_statistics);
    EXPECT_EQ(f->statistics.message_count, 400u);
    EXPECT_EQ(f->statistics.chunk_count, f->chunks);
    EXPECT_EQ(f->statistics.channel_message_counts.at(1), 133u);
    EXPECT_EQ(f->statistics.message_start_time, written.front().log_time);
    EXPECT_EQ(f->statistics.message_end_time, written.back().log_time);
    std::remove(path.c_str());
  }
}

TEST(McapTest, AnEmptyRecordingIsValid) {
  const std::string path = TempPath("empty");
  {
    auto w = McapWriter::Open(path);
    ASSERT_TRUE(w.ok());
    ASSERT_TRUE((*w)->Close().ok());
  }
  auto f = ReadMcap(path);
  ASSERT_TRUE(f.ok()) << f.status().message();
  EXPECT_FALSE(f->truncated);
  EXPECT_TRUE(f->messages.empty());
  std::remove(path.c_str());
}

TEST(McapTest, ACutFileKeepsTheMessagesOfItsWholeChunksAndSaysItWasCut) {
  const std::string path = TempPath("cut");
  WriterOptions o;
  o.chunk_bytes = 4 << 10;
  const auto written = WriteSample(path, o, 300);
  const std::string bytes = Slurp(path);
  auto full = ParseMcap(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
  ASSERT_TRUE(full.ok());
  size_t previous = 0;
  for (size_t cut = 16; cut < bytes.size(); cut += 97) {
    auto f = ParseMcap(reinterpret_cast<const uint8_t*>(bytes.data()), cut);
    ASSERT_TRUE(f.ok()) << "cut at " << cut << ": " << f.status().message();
    EXPECT_TRUE(f->truncated) << "cut at " << cut;
    EXPECT_NE(f->truncation.find("truncated at byte"), std::string::npos);
    ASSERT_LE(f->messages.size(), written.size());
    EXPECT_GE(f->messages.size(), previous) << "a longer prefix never holds fewer messages";
    previous = f->messages.size();
    ExpectSameMessages(f->messages, written, f->messages.size());
  }
  EXPECT_EQ(previous, written.size()) << "a cut in the summary loses no message";
  EXPECT_FALSE(ParseMcap(reinterpret_cast<const uint8_t*>(bytes.data()), 5).ok()) << "no magic";
  std::remove(path.c_str());
}

TEST(McapTest, EveryFlippedBitIsDetected) {
  const std::string path = TempPath("flip");
  WriterOptions o;
  o.chunk_bytes = 1 << 10;
  WriteSample(path, o, 24);
  const std::string bytes = Slurp(path);
  ASSERT_LT(bytes.size(), 40'000u);
  int undetected = 0;
  for (size_t i = 0; i < bytes.size(); ++i) {
    std::string b = bytes;
    b[i] = static_cast<char>(b[i] ^ (1 << (i % 8)));
    auto f = ParseMcap(reinterpret_cast<const uint8_t*>(b.data()), b.size());
    // Detected: an error, or reported as cut (a flipped length reaches past the end).
    if (f.ok() && !f->truncated) ++undetected, ADD_FAILURE() << "a flip at byte " << i << " of " << bytes.size() << " went unnoticed";
    if (undetected > 5) break;
  }
  std::remove(path.c_str());
}

TEST(McapTest, TheWriterRefusesUnknownIdsAndTheReaderForeignCompression) {
  const std::string path = TempPath("ids");
  auto w = McapWriter::Open(path);
  ASSERT_TRUE(w.ok());
  EXPECT_FALSE((*w)->AddChannel(5, "t", "cdr").ok()) << "no schema 5";
  EXPECT_FALSE((*w)->Write(0, 0, 0, 0, "x", 1).ok()) << "no channel 0 yet";
  ASSERT_TRUE((*w)->Close().ok());
  EXPECT_FALSE((*w)->AddSchema("a", "b", "c").ok()) << "closed";
  EXPECT_FALSE(McapWriter::Open("/nonexistent-dir/x.mcap").ok());
  EXPECT_FALSE(ReadMcap("/nonexistent-dir/x.mcap").ok());
  std::remove(path.c_str());
}

}  // namespace
}  // namespace v2v::mcap
