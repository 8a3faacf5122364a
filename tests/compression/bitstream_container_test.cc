#include "compression/bitstream_container.h"

#include <gtest/gtest.h>

#include <cstring>
#include <set>

#include "core/crc32c.h"

namespace v2v::compression {
namespace {

std::vector<uint8_t> Sample() {
  return *WriteContainer(CodecId::kLearnedHyperprior, {64, 100, 40}, {{32, 50, 20}, {16, 25, 10}},
                         {{1, 2, 3}, {4, 5, 6, 7, 8}});
}

// Rewrites the header checksum so a test can reach the checks behind it.
void Reseal(std::vector<uint8_t>& b) {
  const uint32_t crc = Crc32c(b.data(), 48);
  for (int i = 0; i < 4; ++i) b[48 + i] = static_cast<uint8_t>(crc >> (8 * i));
}

ContainerError ErrorOf(const std::vector<uint8_t>& b) {
  ContainerError e = ContainerError::kNone;
  auto r = ParseContainer(b.data(), b.size(), &e);
  EXPECT_EQ(r.ok(), e == ContainerError::kNone);
  return e;
}

TEST(Container, RoundTripsHeaderAndSections) {
  const auto b = Sample();
  EXPECT_EQ(b.size(), kContainerHeaderBytes + 8);
  EXPECT_EQ(std::memcmp(b.data(), "V2VB", 4), 0);
  auto v = ParseContainer(b.data(), b.size());
  ASSERT_TRUE(v.ok()) << v.status();
  EXPECT_EQ(v->header.codec, CodecId::kLearnedHyperprior);
  EXPECT_EQ(v->header.tensor, (Shape3{64, 100, 40}));
  ASSERT_EQ(v->header.latents.size(), 2u);
  EXPECT_EQ(v->header.latents[1], (Shape3{16, 25, 10}));
  ASSERT_EQ(v->sections.size(), 2u);
  EXPECT_EQ(v->header.section_lengths[1], 5u);
  EXPECT_EQ(v->sections[1][4], 8);
  EXPECT_NE(DescribeContainer(*v, b.size()).find("learned-hyperprior"), std::string::npos);
}

TEST(Container, EveryRejectionReason) {
  const auto good = Sample();
  EXPECT_EQ(ErrorOf(good), ContainerError::kNone);
  EXPECT_EQ(ErrorOf({good.begin(), good.begin() + 51}), ContainerError::kTruncated);
  EXPECT_EQ(ErrorOf({good.begin(), good.end() - 1}), ContainerError::kSectionLengthMismatch);
  auto b = good;
  b[0] = 'X';
  EXPECT_EQ(ErrorOf(b), ContainerError::kBadMagic);
  b = good;
  b[20] ^= 1;  // a latent dimension, without resealing
  EXPECT_EQ(ErrorOf(b), ContainerError::kHeaderCrc);
  b = good;
  b[4] = 2;
  Reseal(b);
  EXPECT_EQ(ErrorOf(b), ContainerError::kUnsupportedVersion);
  b = good;
  b[5] = 99;
  Reseal(b);
  EXPECT_EQ(ErrorOf(b), ContainerError::kUnknownCodec);
  b = good;
  b[6] = 1;
  Reseal(b);
  EXPECT_EQ(ErrorOf(b), ContainerError::kBadFlags);
  b = good;
  b[8] = 0, b[9] = 0;  // zero channels
  Reseal(b);
  EXPECT_EQ(ErrorOf(b), ContainerError::kBadShape);
  b = good;
  for (int i = 8; i < 14; ++i) b[i] = 0xFF;  // 65535^3 elements: absurd
  Reseal(b);
  EXPECT_EQ(ErrorOf(b), ContainerError::kBadShape);
  b = good;
  b[14] = 3;
  Reseal(b);
  EXPECT_EQ(ErrorOf(b), ContainerError::kBadShape);
  b = good;
  b[15] = 0;
  Reseal(b);
  EXPECT_EQ(ErrorOf(b), ContainerError::kBadSectionCount);
  b = good;
  b[28] = 200;  // section 0 claims more than the message holds
  Reseal(b);
  EXPECT_EQ(ErrorOf(b), ContainerError::kSectionLengthMismatch);
  b = good;
  b.back() ^= 0x10;
  EXPECT_EQ(ErrorOf(b), ContainerError::kPayloadCrc);
  std::vector<uint8_t> huge(kMaxContainerBytes + 1, 0);
  EXPECT_EQ(ErrorOf(huge), ContainerError::kOversized);
  EXPECT_EQ(ErrorOf({}), ContainerError::kTruncated);
}

TEST(Container, WriterRejectsWhatTheReaderWould) {
  EXPECT_FALSE(WriteContainer(CodecId::kRawFloat32, {0, 1, 1}, {}, {{1}}).ok());
  EXPECT_FALSE(WriteContainer(CodecId::kRawFloat32, {1, 1, 1}, {}, {}).ok());
  EXPECT_FALSE(WriteContainer(CodecId::kRawFloat32, {1, 1, 1}, {}, {{1}, {2}, {3}, {4}, {5}}).ok());
  EXPECT_FALSE(WriteContainer(CodecId::kRawFloat32, {1, 1, 1}, {{1, 1, 1}, {1, 1, 1}, {1, 1, 1}}, {{1}}).ok());
}

TEST(Container, ErrorNamesAreDistinct) {
  std::set<std::string> names;
  for (int e = 0; e < kNumContainerErrors; ++e) names.insert(ContainerErrorName(static_cast<ContainerError>(e)));
  EXPECT_EQ(names.size(), static_cast<size_t>(kNumContainerErrors));
}

}  // namespace
}  // namespace v2v::compression
