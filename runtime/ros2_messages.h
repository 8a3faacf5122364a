// Vendor-neutral structs of the ROS 2 / Autoware messages the runtime speaks (idl/ros2/), one
// per DDS type it publishes or takes, field for field as on the wire, so a ROS 2 stack (Autoware)
// reads a node's output with its own nodes. Every transport backend converts between these and
// its vendor's generated type, as for the v2v messages (runtime/messages.h).
//
// Followed releases: autoware_msgs 1.12.0 (autoware_perception_msgs), ROS 2 jazzy (std_msgs,
// geometry_msgs, builtin_interfaces, unique_identifier_msgs); idl/ros2/README.md.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace v2v::runtime::ros2 {

// builtin_interfaces/msg/Time (and Duration: the same layout).
struct Time {
  int32_t sec = 0;
  uint32_t nanosec = 0;
  bool operator==(const Time& o) const { return sec == o.sec && nanosec == o.nanosec; }
};
// ns -> Time with 0 <= nanosec < 1e9 (negative times round toward -infinity, as rclcpp does).
inline Time TimeFromNs(int64_t ns) {
  int64_t s = ns / 1'000'000'000, r = ns % 1'000'000'000;
  if (r < 0) r += 1'000'000'000, --s;
  return {static_cast<int32_t>(s), static_cast<uint32_t>(r)};
}
inline int64_t NsFromTime(const Time& t) { return int64_t{t.sec} * 1'000'000'000 + t.nanosec; }

struct Header {  // std_msgs/msg/Header
  Time stamp;
  std::string frame_id;
};

struct Vector3 {  // geometry_msgs/msg/Vector3 (and Point)
  double x = 0, y = 0, z = 0;
};
struct Quaternion {  // geometry_msgs/msg/Quaternion
  double x = 0, y = 0, z = 0, w = 1;
};
struct Pose {  // geometry_msgs/msg/Pose
  Vector3 position;
  Quaternion orientation;
};
using Covariance = std::array<double, 36>;  // row-major 6x6 (x, y, z, rot x, rot y, rot z)
struct Point32 {
  float x = 0, y = 0, z = 0;
};

// sensor_msgs/msg/PointField datatypes (frozen upstream).
enum PointDatatype : uint8_t {
  kInt8 = 1, kUint8 = 2, kInt16 = 3, kUint16 = 4, kInt32 = 5, kUint32 = 6, kFloat32 = 7, kFloat64 = 8
};
struct PointField {
  std::string name;
  uint32_t offset = 0;
  uint8_t datatype = kFloat32;
  uint32_t count = 1;
};

// sensor_msgs/msg/PointCloud2: what a LiDAR driver publishes (Autoware:
// /sensing/lidar/concatenated/pointcloud).
struct PointCloud2 {
  Header header;
  uint32_t height = 1, width = 0;
  std::vector<PointField> fields;
  bool is_bigendian = false;
  uint32_t point_step = 0, row_step = 0;
  std::vector<uint8_t> data;
  bool is_dense = true;
};

// nav_msgs/msg/Odometry: what a localiser publishes (Autoware: /localization/kinematic_state).
struct Odometry {
  Header header;
  std::string child_frame_id;
  Pose pose;
  Covariance pose_covariance{};
  Vector3 twist_linear, twist_angular;
  Covariance twist_covariance{};
};

// autoware_perception_msgs/msg/ObjectClassification labels (frozen upstream).
enum ObjectLabel : uint8_t {
  kUnknown = 0, kCar = 1, kTruck = 2, kBus = 3, kTrailer = 4, kMotorcycle = 5, kBicycle = 6, kPedestrian = 7
};
struct ObjectClassification {
  uint8_t label = kUnknown;
  float probability = 0;
};

// autoware_perception_msgs/msg/Shape types.
enum ShapeType : uint8_t { kBoundingBox = 0, kCylinder = 1, kPolygon = 2 };
struct Shape {
  uint8_t type = kBoundingBox;
  std::vector<Point32> footprint;  // geometry_msgs/Polygon points (polygon shapes)
  Vector3 dimensions;              // x: length, y: width, z: height
};

struct PredictedPath {
  std::vector<Pose> path;
  Time time_step;  // builtin_interfaces/Duration
  float confidence = 0;
};

struct PredictedObjectKinematics {
  Pose initial_pose;
  Covariance initial_pose_covariance{};
  Vector3 initial_twist_linear, initial_twist_angular;
  Covariance initial_twist_covariance{};
  Vector3 initial_acceleration_linear, initial_acceleration_angular;
  Covariance initial_acceleration_covariance{};
  std::vector<PredictedPath> predicted_paths;
};

struct PredictedObject {
  std::array<uint8_t, 16> object_id{};  // unique_identifier_msgs/UUID
  float existence_probability = 0;
  std::vector<ObjectClassification> classification;
  PredictedObjectKinematics kinematics;
  Shape shape;
};

// autoware_perception_msgs/msg/PredictedObjects: what Autoware's planning consumes.
struct PredictedObjects {
  Header header;
  std::vector<PredictedObject> objects;
};

}  // namespace v2v::runtime::ros2
