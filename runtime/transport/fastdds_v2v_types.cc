#include "runtime/transport/fastdds_v2v_types.h"

#include <utility>

namespace v2v::runtime::internal {
namespace {

::v2v::FrameHeader ToFastHeader(const FrameHeader& h) {
  ::v2v::FrameHeader f;
  f.sender_id(h.sender_id);
  f.seq(h.seq);
  f.sweep_start_ns(h.sweep_start_ns);
  ::v2v::Pose6 p;
  p.x(h.pose.x), p.y(h.pose.y), p.z(h.pose.z), p.qw(h.pose.qw), p.qx(h.pose.qx), p.qy(h.pose.qy), p.qz(h.pose.qz);
  f.pose(p);
  f.version_major(h.version_major);
  f.version_minor(h.version_minor);
  return f;
}

FrameHeader FromFastHeader(const ::v2v::FrameHeader& f) {
  FrameHeader h;
  h.sender_id = f.sender_id();
  h.seq = f.seq();
  h.sweep_start_ns = f.sweep_start_ns();
  const ::v2v::Pose6& p = f.pose();
  h.pose = {p.x(), p.y(), p.z(), p.qw(), p.qx(), p.qy(), p.qz()};
  h.version_major = f.version_major();
  h.version_minor = f.version_minor();
  return h;
}

}  // namespace

::v2v::FeatureFrame ToFast(const FeatureFrame& f) {
  ::v2v::FeatureFrame s;
  s.header(ToFastHeader(f.header));
  s.codec_id(f.codec_id), s.codec_version(f.codec_version), s.channels(f.channels), s.height(f.height), s.width(f.width),
      s.crc32c(f.crc32c), s.bitstream(f.bitstream);
  return s;
}

::v2v::LidarFrame ToFast(const LidarFrame& f) {
  ::v2v::LidarFrame s;
  s.header(ToFastHeader(f.header));
  s.codec_id(f.codec_id), s.codec_version(f.codec_version), s.num_points(f.num_points), s.crc32c(f.crc32c),
      s.payload(f.payload);
  return s;
}

::v2v::DetectionFrame ToFast(const DetectionFrame& f) {
  ::v2v::DetectionFrame s;
  s.header(ToFastHeader(f.header));
  s.detections().reserve(f.detections.size());
  for (const Detection& d : f.detections) {
    ::v2v::Detection o;
    o.x(d.x), o.y(d.y), o.length(d.length), o.width(d.width), o.heading(d.heading), o.score(d.score), o.waypoints(d.waypoints);
    s.detections().push_back(o);
  }
  return s;
}

::v2v::FleetControl ToFast(const FleetControl& f) {
  ::v2v::FleetControl s;
  s.command(f.command), s.epoch_unix_ns(f.epoch_unix_ns), s.time_scale(f.time_scale), s.run_id(f.run_id);
  return s;
}

FeatureFrame FromFast(::v2v::FeatureFrame&& s) {
  FeatureFrame f;
  f.header = FromFastHeader(s.header());
  f.codec_id = s.codec_id(), f.codec_version = s.codec_version(), f.channels = s.channels();
  f.height = s.height(), f.width = s.width(), f.crc32c = s.crc32c();
  f.bitstream = std::move(s.bitstream());
  return f;
}

LidarFrame FromFast(::v2v::LidarFrame&& s) {
  LidarFrame f;
  f.header = FromFastHeader(s.header());
  f.codec_id = s.codec_id(), f.codec_version = s.codec_version(), f.num_points = s.num_points();
  f.crc32c = s.crc32c();
  f.payload = std::move(s.payload());
  return f;
}

DetectionFrame FromFast(::v2v::DetectionFrame&& s) {
  DetectionFrame f;
  f.header = FromFastHeader(s.header());
  f.detections.reserve(s.detections().size());
  for (const ::v2v::Detection& d : s.detections())
    f.detections.push_back({d.x(), d.y(), d.length(), d.width(), d.heading(), d.score(), d.waypoints()});
  return f;
}

FleetControl FromFast(const ::v2v::FleetControl& s) {
  return FleetControl{s.command(), s.epoch_unix_ns(), s.time_scale(), s.run_id()};
}

}  // namespace v2v::runtime::internal
