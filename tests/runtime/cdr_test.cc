// runtime/transport/cdr.h: the v2v messages as CDR (XCDR1, little endian) and back; the layout
// the IDL fixes (alignment, sizes); malformed bytes are errors, never crashes.
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "runtime/transport/cdr.h"

namespace v2v::runtime {
namespace {

FrameHeader Header() {
  FrameHeader h;
  h.sender_id = 42;
  h.seq = 7;
  h.sweep_start_ns = 1'234'567'890;
  h.pose = {1.5, -2.25, 0.5, 0.9, 0.1, -0.2, 0.3};
  return h;
}

StatusOr<AnyMessage> RoundTrip(const AnyMessage& m) {
  auto bytes = EncodeCdr(m);
  if (!bytes.ok()) return bytes.status();
  return DecodeCdr(KindOf(m), bytes->data(), bytes->size());
}

TEST(CdrTest, EveryV2vKindRoundTrips) {
  FeatureFrame f;
  f.header = Header();
  f.codec_id = 2, f.codec_version = 3, f.channels = 32, f.height = 200, f.width = 80, f.crc32c = 0xDEADBEEF;
  f.bitstream = {1, 2, 3, 250, 0, 9};
  auto back = RoundTrip(f);
  ASSERT_TRUE(back.ok()) << back.status().message();
  const auto& g = std::get<FeatureFrame>(*back);
  EXPECT_EQ(g.header.sender_id, 42u);
  EXPECT_EQ(g.header.seq, 7u);
  EXPECT_EQ(g.header.sweep_start_ns, 1'234'567'890);
  EXPECT_EQ(g.header.pose.qz, 0.3);
  EXPECT_EQ(g.codec_id, 2);
  EXPECT_EQ(g.width, 80u);
  EXPECT_EQ(g.crc32c, 0xDEADBEEFu);
  EXPECT_EQ(g.bitstream, f.bitstream);

  LidarFrame l;
  l.header = Header();
  l.codec_id = 1, l.num_points = 3, l.crc32c = 5, l.payload = {9, 8, 7};
  back = RoundTrip(l);
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(std::get<LidarFrame>(*back).payload, l.payload);
  EXPECT_EQ(std::get<LidarFrame>(*back).num_points, 3u);

  DetectionFrame d;
  d.header = Header();
  for (int i = 0; i < 3; ++i) {
    Detection x{1.0f * i, -2.0f, 4.5f, 1.8f, 0.25f, 0.5f + 0.1f * i, {}};
    for (int k = 0; k < 12; ++k) x.waypoints[static_cast<size_t>(k)] = 0.5f * static_cast<float>(k + i);
    d.detections.push_back(x);
  }
  back = RoundTrip(d);
  ASSERT_TRUE(back.ok()) << back.status().message();
  const auto& e = std::get<DetectionFrame>(*back);
  ASSERT_EQ(e.detections.size(), 3u);
  EXPECT_EQ(e.detections[2].score, d.detections[2].score);
  EXPECT_EQ(e.detections[2].waypoints, d.detections[2].waypoints);

  back = RoundTrip(FleetControl{1, -5, 0.5, 99});
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(std::get<FleetControl>(*back).run_id, 99u);
  EXPECT_EQ(std::get<FleetControl>(*back).time_scale, 0.5);
}

TEST(CdrTest, TheBytesFollowTheIdlLayout) {
  // FleetControl: encapsulation 00 01 00 00 (CDR, little endian), then octet command, 7 bytes
  // of padding to the long long, epoch, time_scale, run_id.
  auto b = EncodeCdr(FleetControl{1, 0x0102030405060708, 2.0, 3});
  ASSERT_TRUE(b.ok());
  ASSERT_EQ(b->size(), 4u + 32u);
  EXPECT_EQ(std::vector<uint8_t>(b->begin(), b->begin() + 5), (std::vector<uint8_t>{0, 1, 0, 0, 1}));
  EXPECT_EQ((*b)[12], 0x08);  // epoch, little endian
  EXPECT_EQ((*b)[19], 0x01);
  double scale;
  std::memcpy(&scale, b->data() + 20, 8);
  EXPECT_EQ(scale, 2.0);
  EXPECT_EQ((*b)[28], 3);
  // DetectionFrame: the header (sender_id, 4 padding, seq, sweep start, 7 doubles of pose, two
  // unsigned shorts = 84 bytes), the sequence length, then 18 floats per detection.
  DetectionFrame d;
  d.header = Header();
  d.detections.resize(2);
  b = EncodeCdr(d);
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(b->size(), 4u + 84u + 4u + 2u * 72u);
  uint32_t n;
  std::memcpy(&n, b->data() + 4 + 84, 4);
  EXPECT_EQ(n, 2u);
}

TEST(CdrTest, MalformedBytesAreErrorsNotCrashes) {
  FeatureFrame f;
  f.header = Header();
  f.bitstream.assign(300, 0xAB);
  auto b = EncodeCdr(f);
  ASSERT_TRUE(b.ok());
  // Every cut is an error.
  for (size_t n = 0; n < b->size(); ++n) EXPECT_FALSE(DecodeCdr(TopicKind::kFeatureFrame, b->data(), n).ok()) << n;
  // A sequence longer than the bytes left: refused before it is allocated.
  std::vector<uint8_t> lying = *b;
  const size_t length_at = 4 + 84 + 2 + 2 + 4 * 4;  // after the header, codec ids and four unsigned longs
  uint32_t huge = 0xFFFFFFF0u;
  std::memcpy(lying.data() + length_at, &huge, 4);
  EXPECT_FALSE(DecodeCdr(TopicKind::kFeatureFrame, lying.data(), lying.size()).ok());
  // Not plain CDR (XCDR2's encapsulation 00 07), and every byte flipped in turn: decoded or refused.
  std::vector<uint8_t> other = *b;
  other[1] = 7;
  EXPECT_FALSE(DecodeCdr(TopicKind::kFeatureFrame, other.data(), other.size()).ok());
  for (size_t i = 0; i < b->size(); ++i) {
    std::vector<uint8_t> flipped = *b;
    flipped[i] ^= 0xFF;
    (void)DecodeCdr(TopicKind::kFeatureFrame, flipped.data(), flipped.size());
    (void)DecodeCdr(TopicKind::kDetectionFrame, flipped.data(), flipped.size());
  }
  // The ROS 2 kinds are not v2v CDR.
  EXPECT_FALSE(EncodeCdr(ros2::Odometry{}).ok());
  EXPECT_FALSE(DecodeCdr(TopicKind::kRos2Odometry, b->data(), b->size()).ok());
}

}  // namespace
}  // namespace v2v::runtime
