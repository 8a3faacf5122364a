#include "runtime/predicted_objects.h"

#include <cmath>

#include "runtime/pose6.h"

namespace v2v::runtime {
namespace {

ros2::Quaternion Yaw(double yaw) { return {0, 0, std::sin(yaw / 2), std::cos(yaw / 2)}; }

}  // namespace

ros2::PredictedObjects ToPredictedObjects(const DetectionFrame& frame, const PredictedObjectsOptions& o) {
  ros2::PredictedObjects out;
  out.header.stamp = ros2::TimeFromNs(frame.header.sweep_start_ns);
  out.header.frame_id = o.world_frame ? o.world_frame_id : o.vehicle_frame_id;
  // Vehicle frame -> output frame (positions, headings); twists stay in each object's frame.
  const Se2 to_out = o.world_frame ? ToSe2(frame.header.pose) : Se2(0, 0, 0);
  auto place = [&](double x, double y) { return to_out * Eigen::Vector2d(x, y); };
  const double z = o.object_height_m / 2;
  const int64_t step_ns = static_cast<int64_t>(std::llround(o.waypoint_step_s * 1e9));
  for (size_t i = 0; i < frame.detections.size(); ++i) {
    const Detection& d = frame.detections[i];
    if (d.score < o.min_score) continue;
    ros2::PredictedObject obj;
    for (int b = 0; b < 4; ++b) obj.object_id[static_cast<size_t>(b)] = static_cast<uint8_t>(frame.header.sender_id >> (8 * b));
    for (int b = 0; b < 8; ++b) obj.object_id[static_cast<size_t>(4 + b)] = static_cast<uint8_t>(frame.header.seq >> (8 * b));
    for (int b = 0; b < 4; ++b) obj.object_id[static_cast<size_t>(12 + b)] = static_cast<uint8_t>(i >> (8 * b));
    obj.existence_probability = d.score;
    obj.classification.push_back({ros2::kCar, 1.0f});
    ros2::PredictedObjectKinematics& k = obj.kinematics;
    const Eigen::Vector2d c0 = place(d.x, d.y);
    k.initial_pose = {{c0.x(), c0.y(), z}, Yaw(d.heading + to_out.heading())};
    // Velocity over the first forecast step, rotated into the object's frame.
    const double vx = (d.waypoints[0] - d.x) / o.waypoint_step_s, vy = (d.waypoints[1] - d.y) / o.waypoint_step_s;
    const double c = std::cos(d.heading), s = std::sin(d.heading);
    k.initial_twist_linear = {c * vx + s * vy, -s * vx + c * vy, 0};
    ros2::PredictedPath path;
    path.time_step = ros2::TimeFromNs(step_ns);
    path.confidence = 1.0f;
    path.path.push_back(k.initial_pose);
    double x = d.x, y = d.y, yaw = d.heading;
    for (size_t w = 0; w + 1 < d.waypoints.size(); w += 2) {
      const double nx = d.waypoints[w], ny = d.waypoints[w + 1];
      if (std::hypot(nx - x, ny - y) >= 0.05) yaw = std::atan2(ny - y, nx - x);
      const Eigen::Vector2d p = place(nx, ny);
      path.path.push_back({{p.x(), p.y(), z}, Yaw(yaw + to_out.heading())});
      x = nx, y = ny;
    }
    k.predicted_paths.push_back(std::move(path));
    obj.shape.type = ros2::kBoundingBox;
    obj.shape.dimensions = {d.length, d.width, o.object_height_m};
    out.objects.push_back(std::move(obj));
  }
  return out;
}

}  // namespace v2v::runtime
