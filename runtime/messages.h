// Vendor-neutral message structs of the runtime, one per IDL type (idl/v2v_messages.idl).
// Every transport backend converts between these and its vendor's generated type, so the
// rest of the runtime never sees vendor code — and never a tensor: payloads are bytes.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <variant>
#include <vector>

#include "runtime/ros2_messages.h"

namespace v2v::runtime {

constexpr uint16_t kMessageVersionMajor = 1;
constexpr uint16_t kMessageVersionMinor = 0;

struct Pose6 {
  double x = 0, y = 0, z = 0;
  double qw = 1, qx = 0, qy = 0, qz = 0;
};

struct FrameHeader {
  uint32_t sender_id = 0;
  uint64_t seq = 0;
  int64_t sweep_start_ns = 0;
  Pose6 pose;
  uint16_t version_major = kMessageVersionMajor;
  uint16_t version_minor = kMessageVersionMinor;
};

// Codec ids on the wire (frozen; never renumber).
enum class FeatureCodecId : uint16_t { kRawFloat32 = 0, kQuantZstd = 1, kLearnedHyperprior = 2, kLearnedSparse = 3 };
enum class LidarCodecId : uint16_t { kRawFloat32 = 0, kDraco = 1 };

struct FeatureFrame {
  FrameHeader header;
  uint16_t codec_id = 0;
  uint16_t codec_version = 0;
  uint32_t channels = 0, height = 0, width = 0;
  uint32_t crc32c = 0;
  std::vector<uint8_t> bitstream;
};

struct LidarFrame {
  FrameHeader header;
  uint16_t codec_id = 0;
  uint16_t codec_version = 0;
  uint32_t num_points = 0;
  uint32_t crc32c = 0;
  std::vector<uint8_t> payload;
};

struct Detection {
  float x = 0, y = 0, length = 0, width = 0, heading = 0, score = 0;
  std::array<float, 12> waypoints{};  // (x, y) at +0.5 ... +3.0 s
};

struct DetectionFrame {
  FrameHeader header;
  std::vector<Detection> detections;
};

enum class FleetCommand : uint8_t { kStart = 0, kStop = 1 };

struct FleetControl {
  uint8_t command = 0;
  int64_t epoch_unix_ns = 0;
  double time_scale = 1.0;
  uint64_t run_id = 0;
};

// Topic kinds (frozen ids); each topic carries exactly one message type. The ROS 2 kinds use
// ROS 2's DDS type names (idl/ros2/), for vehicle stacks.
enum class TopicKind : uint8_t {
  kFeatureFrame = 0, kLidarFrame = 1, kDetectionFrame = 2, kFleetControl = 3,
  kRos2PredictedObjects = 4, kRos2PointCloud2 = 5, kRos2Odometry = 6
};

inline bool IsRos2Kind(TopicKind k) { return k >= TopicKind::kRos2PredictedObjects; }

// Alternatives in TopicKind order.
using AnyMessage = std::variant<FeatureFrame, LidarFrame, DetectionFrame, FleetControl, ros2::PredictedObjects,
                                ros2::PointCloud2, ros2::Odometry>;

// The TopicKind a message alternative belongs to.
inline TopicKind KindOf(const AnyMessage& m) { return static_cast<TopicKind>(m.index()); }

// Default topic names (see deploy/dds/README.md).
inline const char* DefaultTopicName(TopicKind k) {
  switch (k) {
    case TopicKind::kFeatureFrame: return "v2v_features";
    case TopicKind::kLidarFrame: return "v2v_lidar";
    case TopicKind::kDetectionFrame: return "v2v_detections";
    case TopicKind::kFleetControl: return "v2v_fleet_control";
    // Autoware's names
    case TopicKind::kRos2PredictedObjects: return "rt/perception/object_recognition/objects";
    case TopicKind::kRos2PointCloud2: return "rt/sensing/lidar/concatenated/pointcloud";
    case TopicKind::kRos2Odometry: return "rt/localization/kinematic_state";
  }
  return "v2v_unknown";
}

// The DDS topic of a ROS 2 topic name: "/a/b" -> "rt/a/b" (rmw's prefix for topics).
inline std::string DdsTopicOfRos2(const std::string& ros_topic) {
  return "rt" + (ros_topic.empty() || ros_topic[0] != '/' ? "/" + ros_topic : ros_topic);
}

}  // namespace v2v::runtime
