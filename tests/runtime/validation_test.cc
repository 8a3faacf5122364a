#include "runtime/validation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "core/crc32c.h"
#include "runtime/sim_clock.h"

namespace v2v::runtime {
namespace {

constexpr int64_t kNow = 10'000'000'000;

FeatureFrame Good() {
  FeatureFrame f;
  f.header.sender_id = 3;
  f.header.sweep_start_ns = kNow - 50'000'000;
  f.header.pose = {10, 20, 0, 1, 0, 0, 0};
  f.codec_id = static_cast<uint16_t>(FeatureCodecId::kLearnedHyperprior);
  f.channels = 32, f.height = 100, f.width = 250;
  f.bitstream.assign(1000, 7);
  f.crc32c = Crc32c(f.bitstream.data(), f.bitstream.size());
  return f;
}

TEST(Crc32cTest, KnownVector) {
  const char* s = "123456789";
  EXPECT_EQ(Crc32c(reinterpret_cast<const uint8_t*>(s), std::strlen(s)), 0xE3069283u);
  EXPECT_EQ(Crc32c(nullptr, 0), 0u);
}

// One table, one row per reason (Cyclone's invalid-input theory tables in spirit).
TEST(ValidationTest, EveryReasonIsDetected) {
  ValidationLimits l;
  l.self_id = 1;
  l.known_senders = {2, 3};
  struct Case {
    const char* name;
    void (*mutate)(FeatureFrame&);
    RejectReason want;
  };
  const Case cases[] = {
      {"good", [](FeatureFrame&) {}, RejectReason::kNone},
      {"too large", [](FeatureFrame& f) { f.bitstream.assign(5u << 20, 0); }, RejectReason::kTooLarge},
      {"empty", [](FeatureFrame& f) { f.bitstream.clear(); }, RejectReason::kEmptyPayload},
      {"version", [](FeatureFrame& f) { f.header.version_major = 9; }, RejectReason::kBadVersion},
      {"codec", [](FeatureFrame& f) { f.codec_id = 77; }, RejectReason::kUnknownCodec},
      {"shape zero", [](FeatureFrame& f) { f.width = 0; }, RejectReason::kBadShape},
      {"shape huge", [](FeatureFrame& f) { f.channels = 100000; }, RejectReason::kBadShape},
      {"raw size", [](FeatureFrame& f) { f.codec_id = 0; }, RejectReason::kBadShape},
      {"crc", [](FeatureFrame& f) { f.bitstream[10] ^= 1; }, RejectReason::kBadCrc},
      {"nan pose", [](FeatureFrame& f) { f.header.pose.x = std::nan(""); }, RejectReason::kNonFinitePose},
      {"far pose", [](FeatureFrame& f) { f.header.pose.y = 1e9; }, RejectReason::kPoseOutOfBounds},
      {"bad quaternion", [](FeatureFrame& f) { f.header.pose.qw = 2; }, RejectReason::kPoseOutOfBounds},
      {"future", [](FeatureFrame& f) { f.header.sweep_start_ns = kNow + 500'000'000; }, RejectReason::kFromFuture},
      {"old", [](FeatureFrame& f) { f.header.sweep_start_ns = kNow - 5'000'000'000; }, RejectReason::kTooOld},
      {"unknown sender", [](FeatureFrame& f) { f.header.sender_id = 9; }, RejectReason::kUnknownSender},
      {"own", [](FeatureFrame& f) { f.header.sender_id = 1; }, RejectReason::kOwnMessage},
  };
  RejectCounters counters;
  for (const Case& c : cases) {
    FeatureFrame f = Good();
    c.mutate(f);
    const RejectReason r = ValidateFeatureFrame(f, l, kNow);
    EXPECT_EQ(r, c.want) << c.name << ": got " << RejectReasonName(r);
    counters.Add(r);
  }
  EXPECT_EQ(counters.Rejected(), 15u);
  EXPECT_STREQ(RejectReasonName(RejectReason::kBadCrc), "bad_crc");
  // Names are part of the metrics format: frozen, one per reason.
  EXPECT_STREQ(RejectReasonName(RejectReason::kIdentityMismatch), "identity_mismatch");
  EXPECT_STREQ(RejectReasonName(static_cast<RejectReason>(kNumRejectReasons)), "unknown");
}

TEST(ValidationTest, LidarAndDetectionFrames) {
  ValidationLimits l;
  LidarFrame lf;
  lf.header.sweep_start_ns = kNow;
  lf.codec_id = static_cast<uint16_t>(LidarCodecId::kRawFloat32);
  lf.num_points = 10;
  lf.payload.assign(160, 1);
  lf.crc32c = Crc32c(lf.payload.data(), lf.payload.size());
  EXPECT_EQ(ValidateLidarFrame(lf, l, kNow), RejectReason::kNone);
  lf.num_points = 11;
  EXPECT_EQ(ValidateLidarFrame(lf, l, kNow), RejectReason::kBadShape);
  DetectionFrame d;
  d.header.sweep_start_ns = kNow;
  d.detections.push_back({1, 2, 4.5f, 1.8f, 0, 0.9f, {}});
  EXPECT_EQ(ValidateDetectionFrame(d, l, kNow), RejectReason::kNone);
  d.detections[0].waypoints[3] = std::numeric_limits<float>::infinity();
  EXPECT_EQ(ValidateDetectionFrame(d, l, kNow), RejectReason::kBadShape);
}

TEST(SimClockTest, ScalesWallTime) {
  const SimClock c(1'000'000'000, 0.5);
  EXPECT_EQ(c.SimFromWall(3'000'000'000), 1'000'000'000);
  EXPECT_EQ(c.WallFromSim(1'000'000'000), 3'000'000'000);
}

}  // namespace
}  // namespace v2v::runtime
