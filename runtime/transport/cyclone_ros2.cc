#include "runtime/transport/cyclone_ros2.h"

#include <cstring>
#include <vector>

#include "autoware_perception_msgs.h"
#include "nav_msgs.h"
#include "sensor_msgs.h"

namespace v2v::runtime::internal {
namespace {

template <typename Seq, typename T>
void Lend(Seq* s, std::vector<T>& v) {  // the sequence points into v until the write returns
  s->_maximum = s->_length = static_cast<uint32_t>(v.size());
  s->_buffer = v.data();
  s->_release = false;
}

geometry_msgs_msg_dds__Vector3_ ToC(const ros2::Vector3& v) { return {v.x, v.y, v.z}; }
ros2::Vector3 FromC(const geometry_msgs_msg_dds__Vector3_& v) { return {v.x, v.y, v.z}; }
geometry_msgs_msg_dds__Pose_ ToC(const ros2::Pose& p) {
  return {{p.position.x, p.position.y, p.position.z}, {p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w}};
}
ros2::Pose FromC(const geometry_msgs_msg_dds__Pose_& p) {
  return {{p.position.x, p.position.y, p.position.z}, {p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w}};
}
void CopyCov(const ros2::Covariance& from, double* to) { std::memcpy(to, from.data(), sizeof(double) * 36); }
void CopyCov(const double* from, ros2::Covariance* to) { std::memcpy(to->data(), from, sizeof(double) * 36); }

dds_return_t WritePredictedObjects(dds_entity_t writer, const ros2::PredictedObjects& m) {
  using Object = autoware_perception_msgs_msg_dds__PredictedObject_;
  using Path = autoware_perception_msgs_msg_dds__PredictedPath_;
  // Storage for every nested sequence, alive until dds_write returns.
  std::vector<Object> objects(m.objects.size());
  std::vector<std::vector<autoware_perception_msgs_msg_dds__ObjectClassification_>> classes(m.objects.size());
  std::vector<std::vector<Path>> paths(m.objects.size());
  std::vector<std::vector<std::vector<geometry_msgs_msg_dds__Pose_>>> poses(m.objects.size());
  std::vector<std::vector<geometry_msgs_msg_dds__Point32_>> footprints(m.objects.size());
  for (size_t i = 0; i < m.objects.size(); ++i) {
    const ros2::PredictedObject& o = m.objects[i];
    Object& c = objects[i];
    c = Object{};
    std::memcpy(c.object_id.uuid, o.object_id.data(), 16);
    c.existence_probability = o.existence_probability;
    for (const ros2::ObjectClassification& k : o.classification) classes[i].push_back({k.label, k.probability});
    Lend(&c.classification, classes[i]);
    const ros2::PredictedObjectKinematics& k = o.kinematics;
    c.kinematics.initial_pose_with_covariance.pose = ToC(k.initial_pose);
    CopyCov(k.initial_pose_covariance, c.kinematics.initial_pose_with_covariance.covariance);
    c.kinematics.initial_twist_with_covariance.twist = {ToC(k.initial_twist_linear), ToC(k.initial_twist_angular)};
    CopyCov(k.initial_twist_covariance, c.kinematics.initial_twist_with_covariance.covariance);
    c.kinematics.initial_acceleration_with_covariance.accel = {ToC(k.initial_acceleration_linear),
                                                               ToC(k.initial_acceleration_angular)};
    CopyCov(k.initial_acceleration_covariance, c.kinematics.initial_acceleration_with_covariance.covariance);
    poses[i].resize(k.predicted_paths.size());
    for (size_t p = 0; p < k.predicted_paths.size(); ++p) {
      const ros2::PredictedPath& path = k.predicted_paths[p];
      for (const ros2::Pose& pose : path.path) poses[i][p].push_back(ToC(pose));
      Path cp{};
      Lend(&cp.path, poses[i][p]);
      cp.time_step = {path.time_step.sec, path.time_step.nanosec};
      cp.confidence = path.confidence;
      paths[i].push_back(cp);
    }
    Lend(&c.kinematics.predicted_paths, paths[i]);
    c.shape.type = o.shape.type;
    for (const ros2::Point32& pt : o.shape.footprint) footprints[i].push_back({pt.x, pt.y, pt.z});
    Lend(&c.shape.footprint.points, footprints[i]);
    c.shape.dimensions = ToC(o.shape.dimensions);
  }
  autoware_perception_msgs_msg_dds__PredictedObjects_ c{};
  c.header.stamp = {m.header.stamp.sec, m.header.stamp.nanosec};
  c.header.frame_id = const_cast<char*>(m.header.frame_id.c_str());
  Lend(&c.objects, objects);
  return dds_write(writer, &c);
}

ros2::PredictedObjects PredictedObjectsFromC(const autoware_perception_msgs_msg_dds__PredictedObjects_& c) {
  ros2::PredictedObjects m;
  m.header.stamp = {c.header.stamp.sec, c.header.stamp.nanosec};
  m.header.frame_id = c.header.frame_id != nullptr ? c.header.frame_id : "";
  m.objects.resize(c.objects._length);
  for (uint32_t i = 0; i < c.objects._length; ++i) {
    const auto& co = c.objects._buffer[i];
    ros2::PredictedObject& o = m.objects[i];
    std::memcpy(o.object_id.data(), co.object_id.uuid, 16);
    o.existence_probability = co.existence_probability;
    for (uint32_t k = 0; k < co.classification._length; ++k)
      o.classification.push_back({co.classification._buffer[k].label, co.classification._buffer[k].probability});
    const auto& ck = co.kinematics;
    ros2::PredictedObjectKinematics& k = o.kinematics;
    k.initial_pose = FromC(ck.initial_pose_with_covariance.pose);
    CopyCov(ck.initial_pose_with_covariance.covariance, &k.initial_pose_covariance);
    k.initial_twist_linear = FromC(ck.initial_twist_with_covariance.twist.linear);
    k.initial_twist_angular = FromC(ck.initial_twist_with_covariance.twist.angular);
    CopyCov(ck.initial_twist_with_covariance.covariance, &k.initial_twist_covariance);
    k.initial_acceleration_linear = FromC(ck.initial_acceleration_with_covariance.accel.linear);
    k.initial_acceleration_angular = FromC(ck.initial_acceleration_with_covariance.accel.angular);
    CopyCov(ck.initial_acceleration_with_covariance.covariance, &k.initial_acceleration_covariance);
    for (uint32_t p = 0; p < ck.predicted_paths._length; ++p) {
      const auto& cp = ck.predicted_paths._buffer[p];
      ros2::PredictedPath path;
      for (uint32_t q = 0; q < cp.path._length; ++q) path.path.push_back(FromC(cp.path._buffer[q]));
      path.time_step = {cp.time_step.sec, cp.time_step.nanosec};
      path.confidence = cp.confidence;
      k.predicted_paths.push_back(std::move(path));
    }
    o.shape.type = co.shape.type;
    for (uint32_t q = 0; q < co.shape.footprint.points._length; ++q) {
      const auto& pt = co.shape.footprint.points._buffer[q];
      o.shape.footprint.push_back({pt.x, pt.y, pt.z});
    }
    o.shape.dimensions = FromC(co.shape.dimensions);
  }
  return m;
}

void HeaderToC(const ros2::Header& h, std_msgs_msg_dds__Header_* c) {
  c->stamp = {h.stamp.sec, h.stamp.nanosec};
  c->frame_id = const_cast<char*>(h.frame_id.c_str());
}
ros2::Header HeaderFromC(const std_msgs_msg_dds__Header_& c) {
  return {{c.stamp.sec, c.stamp.nanosec}, c.frame_id != nullptr ? c.frame_id : ""};
}

dds_return_t WritePointCloud2(dds_entity_t writer, const ros2::PointCloud2& m) {
  std::vector<sensor_msgs_msg_dds__PointField_> fields;
  for (const ros2::PointField& f : m.fields)
    fields.push_back({const_cast<char*>(f.name.c_str()), f.offset, f.datatype, f.count});
  sensor_msgs_msg_dds__PointCloud2_ c{};
  HeaderToC(m.header, &c.header);
  c.height = m.height, c.width = m.width;
  Lend(&c.fields, fields);
  c.is_bigendian = m.is_bigendian;
  c.point_step = m.point_step, c.row_step = m.row_step;
  c.data._maximum = c.data._length = static_cast<uint32_t>(m.data.size());
  c.data._buffer = const_cast<uint8_t*>(m.data.data());
  c.data._release = false;
  c.is_dense = m.is_dense;
  return dds_write(writer, &c);
}

ros2::PointCloud2 PointCloud2FromC(const sensor_msgs_msg_dds__PointCloud2_& c) {
  ros2::PointCloud2 m;
  m.header = HeaderFromC(c.header);
  m.height = c.height, m.width = c.width;
  for (uint32_t i = 0; i < c.fields._length; ++i) {
    const auto& f = c.fields._buffer[i];
    m.fields.push_back({f.name != nullptr ? f.name : "", f.offset, f.datatype, f.count});
  }
  m.is_bigendian = c.is_bigendian;
  m.point_step = c.point_step, m.row_step = c.row_step;
  m.data.assign(c.data._buffer, c.data._buffer + c.data._length);
  m.is_dense = c.is_dense;
  return m;
}

dds_return_t WriteOdometry(dds_entity_t writer, const ros2::Odometry& m) {
  nav_msgs_msg_dds__Odometry_ c{};
  HeaderToC(m.header, &c.header);
  c.child_frame_id = const_cast<char*>(m.child_frame_id.c_str());
  c.pose.pose = ToC(m.pose);
  CopyCov(m.pose_covariance, c.pose.covariance);
  c.twist.twist = {ToC(m.twist_linear), ToC(m.twist_angular)};
  CopyCov(m.twist_covariance, c.twist.covariance);
  return dds_write(writer, &c);
}

ros2::Odometry OdometryFromC(const nav_msgs_msg_dds__Odometry_& c) {
  ros2::Odometry m;
  m.header = HeaderFromC(c.header);
  m.child_frame_id = c.child_frame_id != nullptr ? c.child_frame_id : "";
  m.pose = FromC(c.pose.pose);
  CopyCov(c.pose.covariance, &m.pose_covariance);
  m.twist_linear = FromC(c.twist.twist.linear);
  m.twist_angular = FromC(c.twist.twist.angular);
  CopyCov(c.twist.covariance, &m.twist_covariance);
  return m;
}

}  // namespace

const dds_topic_descriptor_t* CycloneRos2Descriptor(TopicKind k) {
  switch (k) {
    case TopicKind::kRos2PredictedObjects: return &autoware_perception_msgs_msg_dds__PredictedObjects__desc;
    case TopicKind::kRos2PointCloud2: return &sensor_msgs_msg_dds__PointCloud2__desc;
    case TopicKind::kRos2Odometry: return &nav_msgs_msg_dds__Odometry__desc;
    default: return nullptr;
  }
}

dds_return_t CycloneWriteRos2(dds_entity_t writer, const AnyMessage& m) {
  if (const auto* o = std::get_if<ros2::PredictedObjects>(&m)) return WritePredictedObjects(writer, *o);
  if (const auto* c = std::get_if<ros2::PointCloud2>(&m)) return WritePointCloud2(writer, *c);
  if (const auto* d = std::get_if<ros2::Odometry>(&m)) return WriteOdometry(writer, *d);
  return DDS_RETCODE_BAD_PARAMETER;
}

AnyMessage CycloneRos2FromSample(TopicKind k, const void* sample) {
  switch (k) {
    case TopicKind::kRos2PredictedObjects:
      return PredictedObjectsFromC(*static_cast<const autoware_perception_msgs_msg_dds__PredictedObjects_*>(sample));
    case TopicKind::kRos2PointCloud2:
      return PointCloud2FromC(*static_cast<const sensor_msgs_msg_dds__PointCloud2_*>(sample));
    case TopicKind::kRos2Odometry: return OdometryFromC(*static_cast<const nav_msgs_msg_dds__Odometry_*>(sample));
    default: return FleetControl{};
  }
}

}  // namespace v2v::runtime::internal
