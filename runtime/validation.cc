#include "runtime/validation.h"

#include <cmath>

#include "core/crc32c.h"

namespace v2v::runtime {
namespace {

RejectReason CheckHeader(const FrameHeader& h, const ValidationLimits& l, int64_t now_ns) {
  if (h.version_major != kMessageVersionMajor) return RejectReason::kBadVersion;
  if (h.sender_id == l.self_id) return RejectReason::kOwnMessage;
  if (!l.known_senders.empty() && !l.known_senders.count(h.sender_id)) return RejectReason::kUnknownSender;
  const Pose6& p = h.pose;
  for (double v : {p.x, p.y, p.z, p.qw, p.qx, p.qy, p.qz})
    if (!std::isfinite(v)) return RejectReason::kNonFinitePose;
  const double qn = p.qw * p.qw + p.qx * p.qx + p.qy * p.qy + p.qz * p.qz;
  if (std::abs(p.x) > l.max_abs_position_m || std::abs(p.y) > l.max_abs_position_m ||
      std::abs(p.z) > l.max_abs_position_m || std::abs(qn - 1.0) > 1e-3)
    return RejectReason::kPoseOutOfBounds;
  if (h.sweep_start_ns > now_ns + l.max_future_ns) return RejectReason::kFromFuture;
  if (h.sweep_start_ns < now_ns - l.max_age_ns) return RejectReason::kTooOld;
  return RejectReason::kNone;
}

}  // namespace

const char* RejectReasonName(RejectReason r) {
  static const char* kNames[kNumRejectReasons] = {
      "none", "too_large", "empty_payload", "bad_version", "unknown_codec", "bad_shape", "bad_crc",
      "non_finite_pose", "pose_out_of_bounds", "from_future", "too_old", "unknown_sender", "own_message", "rate_limited",
      "non_monotonic", "implausible_motion", "identity_mismatch", "duplicate", "identity_conflict",
      "before_start", "off_period"};
  const size_t i = static_cast<size_t>(r);
  return i < kNumRejectReasons ? kNames[i] : "unknown";
}

uint64_t RejectCounters::Rejected() const {
  uint64_t n = 0;
  for (size_t i = 1; i < by_reason.size(); ++i) n += by_reason[i];
  return n;
}

RejectReason ValidateFeatureFrame(const FeatureFrame& f, const ValidationLimits& l, int64_t now_ns) {
  if (f.bitstream.size() > l.max_payload_bytes) return RejectReason::kTooLarge;
  if (f.bitstream.empty()) return RejectReason::kEmptyPayload;
  if (const RejectReason r = CheckHeader(f.header, l, now_ns); r != RejectReason::kNone) return r;
  if (f.codec_id > static_cast<uint16_t>(FeatureCodecId::kLearnedSparse)) return RejectReason::kUnknownCodec;
  if (f.channels == 0 || f.height == 0 || f.width == 0 || f.channels > l.max_channels || f.height > l.max_height ||
      f.width > l.max_width)
    return RejectReason::kBadShape;
  if (f.codec_id == static_cast<uint16_t>(FeatureCodecId::kRawFloat32) &&
      static_cast<uint64_t>(f.channels) * f.height * f.width * 4 != f.bitstream.size())
    return RejectReason::kBadShape;
  if (Crc32c(f.bitstream.data(), f.bitstream.size()) != f.crc32c) return RejectReason::kBadCrc;
  return RejectReason::kNone;
}

RejectReason ValidateLidarFrame(const LidarFrame& f, const ValidationLimits& l, int64_t now_ns) {
  if (f.payload.size() > l.max_payload_bytes) return RejectReason::kTooLarge;
  if (f.payload.empty()) return RejectReason::kEmptyPayload;
  if (const RejectReason r = CheckHeader(f.header, l, now_ns); r != RejectReason::kNone) return r;
  if (f.codec_id > static_cast<uint16_t>(LidarCodecId::kDraco)) return RejectReason::kUnknownCodec;
  if (f.num_points == 0 || f.num_points > l.max_lidar_points) return RejectReason::kBadShape;
  if (f.codec_id == static_cast<uint16_t>(LidarCodecId::kRawFloat32) &&
      static_cast<uint64_t>(f.num_points) * 16 != f.payload.size())
    return RejectReason::kBadShape;
  if (Crc32c(f.payload.data(), f.payload.size()) != f.crc32c) return RejectReason::kBadCrc;
  return RejectReason::kNone;
}

RejectReason ValidateDetectionFrame(const DetectionFrame& f, const ValidationLimits& l, int64_t now_ns) {
  if (f.detections.size() > l.max_detections) return RejectReason::kTooLarge;
  if (const RejectReason r = CheckHeader(f.header, l, now_ns); r != RejectReason::kNone) return r;
  for (const Detection& d : f.detections) {
    bool finite = std::isfinite(d.x) && std::isfinite(d.y) && std::isfinite(d.length) && std::isfinite(d.width) &&
                  std::isfinite(d.heading) && std::isfinite(d.score);
    for (float w : d.waypoints) finite = finite && std::isfinite(w);
    if (!finite || d.length < 0 || d.width < 0 || d.length > 50 || d.width > 50) return RejectReason::kBadShape;
  }
  return RejectReason::kNone;
}

}  // namespace v2v::runtime
