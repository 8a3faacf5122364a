#include "runtime/transport/fastdds_ros2.h"

#include <algorithm>

#include "autoware_perception_msgsPubSubTypes.h"
#include "nav_msgsPubSubTypes.h"
#include "sensor_msgsPubSubTypes.h"

namespace v2v::runtime::internal {
namespace {

namespace geo = geometry_msgs::msg::dds_;
namespace aw = autoware_perception_msgs::msg::dds_;

geo::Vector3_ ToF(const ros2::Vector3& v) {
  geo::Vector3_ f;
  f.x(v.x), f.y(v.y), f.z(v.z);
  return f;
}
ros2::Vector3 FromF(const geo::Vector3_& f) { return {f.x(), f.y(), f.z()}; }
geo::Pose_ ToF(const ros2::Pose& p) {
  geo::Pose_ f;
  f.position().x(p.position.x), f.position().y(p.position.y), f.position().z(p.position.z);
  f.orientation().x(p.orientation.x), f.orientation().y(p.orientation.y), f.orientation().z(p.orientation.z),
      f.orientation().w(p.orientation.w);
  return f;
}
ros2::Pose FromF(const geo::Pose_& f) {
  return {{f.position().x(), f.position().y(), f.position().z()},
          {f.orientation().x(), f.orientation().y(), f.orientation().z(), f.orientation().w()}};
}

aw::PredictedObjects_ ToF(const ros2::PredictedObjects& m) {
  aw::PredictedObjects_ f;
  f.header().stamp().sec(m.header.stamp.sec);
  f.header().stamp().nanosec(m.header.stamp.nanosec);
  f.header().frame_id(m.header.frame_id);
  for (const ros2::PredictedObject& o : m.objects) {
    aw::PredictedObject_ fo;
    std::copy(o.object_id.begin(), o.object_id.end(), fo.object_id().uuid().begin());
    fo.existence_probability(o.existence_probability);
    for (const ros2::ObjectClassification& c : o.classification) {
      aw::ObjectClassification_ fc;
      fc.label(c.label), fc.probability(c.probability);
      fo.classification().push_back(fc);
    }
    const ros2::PredictedObjectKinematics& k = o.kinematics;
    aw::PredictedObjectKinematics_& fk = fo.kinematics();
    fk.initial_pose_with_covariance().pose(ToF(k.initial_pose));
    fk.initial_pose_with_covariance().covariance(k.initial_pose_covariance);
    fk.initial_twist_with_covariance().twist().linear(ToF(k.initial_twist_linear));
    fk.initial_twist_with_covariance().twist().angular(ToF(k.initial_twist_angular));
    fk.initial_twist_with_covariance().covariance(k.initial_twist_covariance);
    fk.initial_acceleration_with_covariance().accel().linear(ToF(k.initial_acceleration_linear));
    fk.initial_acceleration_with_covariance().accel().angular(ToF(k.initial_acceleration_angular));
    fk.initial_acceleration_with_covariance().covariance(k.initial_acceleration_covariance);
    for (const ros2::PredictedPath& p : k.predicted_paths) {
      aw::PredictedPath_ fp;
      for (const ros2::Pose& pose : p.path) fp.path().push_back(ToF(pose));
      fp.time_step().sec(p.time_step.sec), fp.time_step().nanosec(p.time_step.nanosec);
      fp.confidence(p.confidence);
      fk.predicted_paths().push_back(fp);
    }
    fo.shape().type(o.shape.type);
    for (const ros2::Point32& pt : o.shape.footprint) {
      geo::Point32_ fpt;
      fpt.x(pt.x), fpt.y(pt.y), fpt.z(pt.z);
      fo.shape().footprint().points().push_back(fpt);
    }
    fo.shape().dimensions(ToF(o.shape.dimensions));
    f.objects().push_back(fo);
  }
  return f;
}

ros2::PredictedObjects FromF(const aw::PredictedObjects_& f) {
  ros2::PredictedObjects m;
  m.header.stamp = {f.header().stamp().sec(), f.header().stamp().nanosec()};
  m.header.frame_id = f.header().frame_id();
  for (const aw::PredictedObject_& fo : f.objects()) {
    ros2::PredictedObject o;
    std::copy(fo.object_id().uuid().begin(), fo.object_id().uuid().end(), o.object_id.begin());
    o.existence_probability = fo.existence_probability();
    for (const aw::ObjectClassification_& c : fo.classification()) o.classification.push_back({c.label(), c.probability()});
    const aw::PredictedObjectKinematics_& fk = fo.kinematics();
    ros2::PredictedObjectKinematics& k = o.kinematics;
    k.initial_pose = FromF(fk.initial_pose_with_covariance().pose());
    k.initial_pose_covariance = fk.initial_pose_with_covariance().covariance();
    k.initial_twist_linear = FromF(fk.initial_twist_with_covariance().twist().linear());
    k.initial_twist_angular = FromF(fk.initial_twist_with_covariance().twist().angular());
    k.initial_twist_covariance = fk.initial_twist_with_covariance().covariance();
    k.initial_acceleration_linear = FromF(fk.initial_acceleration_with_covariance().accel().linear());
    k.initial_acceleration_angular = FromF(fk.initial_acceleration_with_covariance().accel().angular());
    k.initial_acceleration_covariance = fk.initial_acceleration_with_covariance().covariance();
    for (const aw::PredictedPath_& fp : fk.predicted_paths()) {
      ros2::PredictedPath p;
      for (const geo::Pose_& pose : fp.path()) p.path.push_back(FromF(pose));
      p.time_step = {fp.time_step().sec(), fp.time_step().nanosec()};
      p.confidence = fp.confidence();
      k.predicted_paths.push_back(std::move(p));
    }
    o.shape.type = fo.shape().type();
    for (const geo::Point32_& pt : fo.shape().footprint().points()) o.shape.footprint.push_back({pt.x(), pt.y(), pt.z()});
    o.shape.dimensions = FromF(fo.shape().dimensions());
    m.objects.push_back(std::move(o));
  }
  return m;
}

void HeaderToF(const ros2::Header& h, std_msgs::msg::dds_::Header_* f) {
  f->stamp().sec(h.stamp.sec);
  f->stamp().nanosec(h.stamp.nanosec);
  f->frame_id(h.frame_id);
}
ros2::Header HeaderFromF(const std_msgs::msg::dds_::Header_& f) {
  return {{f.stamp().sec(), f.stamp().nanosec()}, f.frame_id()};
}

sensor_msgs::msg::dds_::PointCloud2_ ToF(const ros2::PointCloud2& m) {
  sensor_msgs::msg::dds_::PointCloud2_ f;
  HeaderToF(m.header, &f.header());
  f.height(m.height), f.width(m.width);
  for (const ros2::PointField& p : m.fields) {
    sensor_msgs::msg::dds_::PointField_ fp;
    fp.name(p.name), fp.offset(p.offset), fp.datatype(p.datatype), fp.count(p.count);
    f.fields().push_back(fp);
  }
  f.is_bigendian(m.is_bigendian), f.point_step(m.point_step), f.row_step(m.row_step);
  f.data(m.data);
  f.is_dense(m.is_dense);
  return f;
}

ros2::PointCloud2 FromF(sensor_msgs::msg::dds_::PointCloud2_&& f) {
  ros2::PointCloud2 m;
  m.header = HeaderFromF(f.header());
  m.height = f.height(), m.width = f.width();
  for (const auto& p : f.fields()) m.fields.push_back({p.name(), p.offset(), p.datatype(), p.count()});
  m.is_bigendian = f.is_bigendian(), m.point_step = f.point_step(), m.row_step = f.row_step();
  m.data = std::move(f.data());
  m.is_dense = f.is_dense();
  return m;
}

nav_msgs::msg::dds_::Odometry_ ToF(const ros2::Odometry& m) {
  nav_msgs::msg::dds_::Odometry_ f;
  HeaderToF(m.header, &f.header());
  f.child_frame_id(m.child_frame_id);
  f.pose().pose(ToF(m.pose));
  f.pose().covariance(m.pose_covariance);
  f.twist().twist().linear(ToF(m.twist_linear));
  f.twist().twist().angular(ToF(m.twist_angular));
  f.twist().covariance(m.twist_covariance);
  return f;
}

ros2::Odometry FromF(const nav_msgs::msg::dds_::Odometry_& f) {
  ros2::Odometry m;
  m.header = HeaderFromF(f.header());
  m.child_frame_id = f.child_frame_id();
  m.pose = FromF(f.pose().pose());
  m.pose_covariance = f.pose().covariance();
  m.twist_linear = FromF(f.twist().twist().linear());
  m.twist_angular = FromF(f.twist().twist().angular());
  m.twist_covariance = f.twist().covariance();
  return m;
}

}  // namespace

eprosima::fastdds::dds::TypeSupport FastRos2Type(TopicKind k) {
  switch (k) {
    case TopicKind::kRos2PredictedObjects: return eprosima::fastdds::dds::TypeSupport(new aw::PredictedObjects_PubSubType());
    case TopicKind::kRos2PointCloud2:
      return eprosima::fastdds::dds::TypeSupport(new sensor_msgs::msg::dds_::PointCloud2_PubSubType());
    case TopicKind::kRos2Odometry: return eprosima::fastdds::dds::TypeSupport(new nav_msgs::msg::dds_::Odometry_PubSubType());
    default: return eprosima::fastdds::dds::TypeSupport(nullptr);
  }
}

bool FastWriteRos2(eprosima::fastdds::dds::DataWriter* writer, const AnyMessage& m) {
  if (const auto* o = std::get_if<ros2::PredictedObjects>(&m)) {
    aw::PredictedObjects_ f = ToF(*o);
    return writer->write(&f);
  }
  if (const auto* c = std::get_if<ros2::PointCloud2>(&m)) {
    sensor_msgs::msg::dds_::PointCloud2_ f = ToF(*c);
    return writer->write(&f);
  }
  if (const auto* d = std::get_if<ros2::Odometry>(&m)) {
    nav_msgs::msg::dds_::Odometry_ f = ToF(*d);
    return writer->write(&f);
  }
  return false;
}

eprosima::fastrtps::types::ReturnCode_t FastTakeRos2(eprosima::fastdds::dds::DataReader* reader, TopicKind k,
                                                      AnyMessage* out, eprosima::fastdds::dds::SampleInfo* info) {
  using eprosima::fastrtps::types::ReturnCode_t;
  switch (k) {
    case TopicKind::kRos2PredictedObjects: {
      aw::PredictedObjects_ s;
      const ReturnCode_t rc = reader->take_next_sample(&s, info);
      if (rc == ReturnCode_t::RETCODE_OK && info->valid_data) *out = FromF(s);
      return rc;
    }
    case TopicKind::kRos2PointCloud2: {
      sensor_msgs::msg::dds_::PointCloud2_ s;
      const ReturnCode_t rc = reader->take_next_sample(&s, info);
      if (rc == ReturnCode_t::RETCODE_OK && info->valid_data) *out = FromF(std::move(s));
      return rc;
    }
    case TopicKind::kRos2Odometry: {
      nav_msgs::msg::dds_::Odometry_ s;
      const ReturnCode_t rc = reader->take_next_sample(&s, info);
      if (rc == ReturnCode_t::RETCODE_OK && info->valid_data) *out = FromF(s);
      return rc;
    }
    default: return ReturnCode_t::RETCODE_BAD_PARAMETER;
  }
}

}  // namespace v2v::runtime::internal
