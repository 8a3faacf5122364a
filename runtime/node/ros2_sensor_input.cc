#include "runtime/node/ros2_sensor_input.h"

#include <cmath>
#include <cstring>
#include <string>

namespace v2v::runtime {
namespace {

struct Field {
  uint32_t offset = 0;
  uint8_t datatype = 0;
  bool found = false;
};

Field Find(const ros2::PointCloud2& c, const char* name) {
  Field f;
  for (const ros2::PointField& p : c.fields)
    if (p.name == name && p.count == 1) f = {p.offset, p.datatype, true};
  return f;
}

uint32_t SizeOf(uint8_t datatype) { return datatype == ros2::kFloat32 ? 4 : datatype == ros2::kUint8 ? 1 : 0; }

float ReadFloat(const uint8_t* p) {
  float v;
  std::memcpy(&v, p, sizeof(v));
  return v;
}

}  // namespace

const char* SensorInputRejectName(SensorInputReject r) {
  static const char* kNames[kNumSensorInputRejects] = {"none", "bad_fields", "bad_layout", "too_many_points",
                                                       "non_finite_pose", "pose_out_of_bounds", "out_of_order", "no_pose"};
  const size_t i = static_cast<size_t>(r);
  return i < kNumSensorInputRejects ? kNames[i] : "unknown";
}

SensorInputReject DecodePointCloud2(const ros2::PointCloud2& c, const SensorInputLimits& l, std::vector<SensorPoint>* out) {
  const uint64_t n = uint64_t{c.width} * c.height;
  if (n > l.max_points) return SensorInputReject::kTooManyPoints;
  if (n == 0) return SensorInputReject::kBadLayout;  // no points (and no rows to walk)
  const Field x = Find(c, "x"), y = Find(c, "y"), z = Find(c, "z"), in = Find(c, "intensity");
  for (const Field* f : {&x, &y, &z})
    if (!f->found || f->datatype != ros2::kFloat32) return SensorInputReject::kBadFields;
  if (!in.found || SizeOf(in.datatype) == 0) return SensorInputReject::kBadFields;
  if (c.is_bigendian) return SensorInputReject::kBadLayout;
  for (const Field* f : {&x, &y, &z, &in})
    if (uint64_t{f->offset} + SizeOf(f->datatype) > c.point_step) return SensorInputReject::kBadLayout;
  if (uint64_t{c.row_step} < uint64_t{c.point_step} * c.width || uint64_t{c.row_step} * c.height != c.data.size())
    return SensorInputReject::kBadLayout;
  out->clear();
  out->reserve(static_cast<size_t>(n));
  for (uint32_t r = 0; r < c.height; ++r) {
    const uint8_t* row = c.data.data() + uint64_t{r} * c.row_step;
    for (uint32_t k = 0; k < c.width; ++k) {
      const uint8_t* p = row + uint64_t{k} * c.point_step;
      SensorPoint s{ReadFloat(p + x.offset), ReadFloat(p + y.offset), ReadFloat(p + z.offset), 0};
      s.intensity = in.datatype == ros2::kFloat32 ? ReadFloat(p + in.offset) : static_cast<float>(p[in.offset]) / 255.0f;
      if (!std::isfinite(s.x) || !std::isfinite(s.y) || !std::isfinite(s.z)) continue;
      if (!std::isfinite(s.intensity)) s.intensity = 0;
      out->push_back(s);
    }
  }
  return SensorInputReject::kNone;
}

SensorInputReject DecodeOdometry(const ros2::Odometry& o, const SensorInputLimits& l, Se2* pose) {
  const ros2::Vector3& p = o.pose.position;
  const ros2::Quaternion& q = o.pose.orientation;
  for (double v : {p.x, p.y, p.z, q.x, q.y, q.z, q.w})
    if (!std::isfinite(v)) return SensorInputReject::kNonFinitePose;
  if (std::abs(p.x) > l.max_abs_position_m || std::abs(p.y) > l.max_abs_position_m || std::abs(p.z) > l.max_abs_position_m)
    return SensorInputReject::kPoseOutOfBounds;
  if (std::abs(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w - 1.0) > 1e-3) return SensorInputReject::kPoseOutOfBounds;
  const double yaw = std::atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z));
  *pose = Se2(p.x, p.y, yaw);
  return SensorInputReject::kNone;
}

}  // namespace v2v::runtime
