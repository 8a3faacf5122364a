// Validation of every received sample before anything uses it (DESIGN.md: nothing from
// the network is trusted). A frame is checked for size bounds, message version, codec id
// and version, tensor shape bounds, CRC-32C of its payload, finite and plausible pose,
// sweep time neither in the future nor older than max age, and a known sender. The first
// failing check is the reason; callers count reasons and drop the frame.
#pragma once

#include <array>
#include <cstdint>
#include <set>
#include <string>

#include "runtime/messages.h"

namespace v2v::runtime {

// Frozen values: reports and metrics files use them.
enum class RejectReason : uint8_t {
  kNone = 0,
  kTooLarge = 1,
  kEmptyPayload = 2,
  kBadVersion = 3,
  kUnknownCodec = 4,
  kBadShape = 5,
  kBadCrc = 6,
  kNonFinitePose = 7,
  kPoseOutOfBounds = 8,
  kFromFuture = 9,
  kTooOld = 10,
  kUnknownSender = 11,
  kOwnMessage = 12,
  kRateLimited = 13,  // valid, but its sender exceeded its frame rate (runtime/node/rate_limiter.h)
  kNonMonotonic = 14,      // newer seq, sweep start not later (runtime/node/plausibility.h)
  kImplausibleMotion = 15, // the sender moved faster than a vehicle can (runtime/node/plausibility.h)
  kIdentityMismatch = 16,  // the writer's DDS identity (partition sdv_<k>) is not the header's sender
  kDuplicate = 17,         // a (sender, seq) already taken: the first sample wins (runtime/node/sequence_claims.h)
  kIdentityConflict = 18,  // another DDS writer speaks for this sender (runtime/node/sender_bindings.h)
  kBeforeStart = 19,       // taken before the receiver's first sweep: no fleet frame exists yet
  kOffPeriod = 20,         // newer seq, sweep start not on the sender's period grid (runtime/node/plausibility.h)
};
constexpr int kNumRejectReasons = 21;
const char* RejectReasonName(RejectReason r);

struct ValidationLimits {
  size_t max_payload_bytes = 4u << 20;
  uint32_t max_channels = 512, max_height = 2048, max_width = 2048;
  uint32_t max_lidar_points = 400'000;
  size_t max_detections = 2000;
  int64_t max_future_ns = 100'000'000;  // sweep start may lead the receiver's clock by this
  int64_t max_age_ns = 1'000'000'000;
  double max_abs_position_m = 1e5;
  uint32_t self_id = UINT32_MAX;
  std::set<uint32_t> known_senders;  // empty: any sender
};

RejectReason ValidateFeatureFrame(const FeatureFrame& f, const ValidationLimits& l, int64_t now_ns);
RejectReason ValidateLidarFrame(const LidarFrame& f, const ValidationLimits& l, int64_t now_ns);
RejectReason ValidateDetectionFrame(const DetectionFrame& f, const ValidationLimits& l, int64_t now_ns);

struct RejectCounters {
  std::array<uint64_t, kNumRejectReasons> by_reason{};
  void Add(RejectReason r) { ++by_reason[static_cast<size_t>(r)]; }
  uint64_t Rejected() const;  // all but kNone
};

}  // namespace v2v::runtime
