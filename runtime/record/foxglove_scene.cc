#include "runtime/record/foxglove_scene.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

namespace v2v::runtime {
namespace {

using nlohmann::json;

json Time(int64_t ns) {
  const ros2::Time t = ros2::TimeFromNs(std::max<int64_t>(ns, 0));  // foxglove time is unsigned
  return {{"sec", t.sec}, {"nsec", t.nanosec}};
}
json Vec(double x, double y, double z) { return {{"x", x}, {"y", y}, {"z", z}}; }
json Quat(const ros2::Quaternion& q) { return {{"x", q.x}, {"y", q.y}, {"z", q.z}, {"w", q.w}}; }
json Pose(const ros2::Pose& p) { return {{"position", Vec(p.position.x, p.position.y, p.position.z)}, {"orientation", Quat(p.orientation)}}; }
json Color(double r, double g, double b, double a) { return {{"r", r}, {"g", g}, {"b", b}, {"a", a}}; }

}  // namespace

std::string SceneUpdateJson(const ros2::PredictedObjects& objects, const std::string& entity_id) {
  json cubes = json::array(), lines = json::array();
  for (const ros2::PredictedObject& o : objects.objects) {
    const double p = std::clamp(static_cast<double>(o.existence_probability), 0.0, 1.0);
    const auto& d = o.shape.dimensions;
    // Low scores blue and faint, high ones orange and solid.
    cubes.push_back({{"pose", Pose(o.kinematics.initial_pose)}, {"size", Vec(d.x, d.y, d.z)},
                     {"color", Color(0.2 + 0.8 * p, 0.4, 1.0 - 0.8 * p, 0.25 + 0.5 * p)}});
    if (o.kinematics.predicted_paths.empty()) continue;
    json points = json::array();
    for (const ros2::Pose& w : o.kinematics.predicted_paths[0].path) points.push_back(Vec(w.position.x, w.position.y, w.position.z));
    lines.push_back({{"type", 0}, {"pose", Pose(ros2::Pose{{0, 0, 0}, {0, 0, 0, 1}})}, {"thickness", 0.15}, {"scale_invariant", false},
                     {"points", points}, {"color", Color(1.0, 0.85, 0.1, 0.9)}, {"colors", json::array()},
                     {"indices", json::array()}});
  }
  const int64_t stamp = static_cast<int64_t>(objects.header.stamp.sec) * 1'000'000'000 + objects.header.stamp.nanosec;
  json entity = {{"timestamp", Time(stamp)}, {"frame_id", objects.header.frame_id}, {"id", entity_id},
                 {"lifetime", {{"sec", 0}, {"nsec", 0}}}, {"frame_locked", false}, {"metadata", json::array()},
                 {"arrows", json::array()}, {"cubes", cubes}, {"spheres", json::array()}, {"cylinders", json::array()},
                 {"lines", lines}, {"triangles", json::array()}, {"texts", json::array()}, {"models", json::array()}};
  return json{{"deletions", json::array()}, {"entities", json::array({entity})}}.dump();
}

std::string FrameTransformJson(int64_t stamp_ns, const std::string& parent, const std::string& child, const Se2& pose) {
  const double h = pose.heading();
  return json{{"timestamp", Time(stamp_ns)}, {"parent_frame_id", parent}, {"child_frame_id", child},
              {"translation", Vec(pose.x(), pose.y(), 0)}, {"rotation", Quat({0, 0, std::sin(h / 2), std::cos(h / 2)})}}
      .dump();
}

const char* const kSceneUpdateSchema = R"({"title":"foxglove.SceneUpdate","type":"object","properties":{)"
                                       R"("deletions":{"type":"array"},"entities":{"type":"array"}}})";
const char* const kFrameTransformSchema = R"({"title":"foxglove.FrameTransform","type":"object","properties":{)"
                                          R"("timestamp":{"type":"object"},"parent_frame_id":{"type":"string"},)"
                                          R"("child_frame_id":{"type":"string"},"translation":{"type":"object"},)"
                                          R"("rotation":{"type":"object"}}})";

}  // namespace v2v::runtime
