#include "runtime/record/foxglove_scene.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>
#include <openssl/evp.h>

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

json Entity(int64_t stamp_ns, const std::string& frame_id, const std::string& id, json cubes, json lines) {
  return {{"timestamp", Time(stamp_ns)}, {"frame_id", frame_id}, {"id", id},
          {"lifetime", {{"sec", 0}, {"nsec", 0}}}, {"frame_locked", false}, {"metadata", json::array()},
          {"arrows", json::array()}, {"cubes", std::move(cubes)}, {"spheres", json::array()}, {"cylinders", json::array()},
          {"lines", std::move(lines)}, {"triangles", json::array()}, {"texts", json::array()}, {"models", json::array()}};
}

// JSON carries foxglove's `bytes` fields as base64 (libcrypto's encoder).
std::string Base64(const std::vector<uint8_t>& bytes) {
  std::string out(4 * ((bytes.size() + 2) / 3) + 1, '\0');
  const int n = EVP_EncodeBlock(reinterpret_cast<unsigned char*>(out.data()), bytes.data(), static_cast<int>(bytes.size()));
  out.resize(static_cast<size_t>(std::max(n, 0)));
  return out;
}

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
  const json entity = Entity(stamp, objects.header.frame_id, entity_id, std::move(cubes), std::move(lines));
  return json{{"deletions", json::array()}, {"entities", json::array({entity})}}.dump();
}

std::string GroundTruthSceneJson(int64_t stamp_ns, const std::string& frame_id, const std::vector<GroundTruthBox>& boxes,
                                 const std::string& entity_id) {
  json cubes = json::array();
  for (const GroundTruthBox& b : boxes) {
    const double h = b.box.heading;
    const ros2::Pose pose{{b.box.center.x(), b.box.center.y(), b.height / 2}, {0, 0, std::sin(h / 2), std::cos(h / 2)}};
    cubes.push_back({{"pose", Pose(pose)}, {"size", Vec(b.box.length, b.box.width, b.height)},
                     {"color", b.is_sdv ? Color(0.1, 0.8, 0.9, 0.3) : Color(0.1, 0.9, 0.2, 0.3)}});
  }
  const json entity = Entity(stamp_ns, frame_id, entity_id, std::move(cubes), json::array());
  return json{{"deletions", json::array()}, {"entities", json::array({entity})}}.dump();
}

std::string PointCloudJson(int64_t stamp_ns, const std::string& frame_id, const std::vector<SensorPoint>& points,
                           size_t max_points) {
  const size_t stride = max_points == 0 ? 1 : std::max<size_t>(1, (points.size() + max_points - 1) / max_points);
  std::vector<uint8_t> data;
  data.reserve((points.size() / stride + 1) * sizeof(float) * 4);
  for (size_t i = 0; i < points.size(); i += stride) {
    const float v[4] = {points[i].x, points[i].y, points[i].z, points[i].intensity};
    const size_t at = data.size();
    data.resize(at + sizeof(v));
    std::memcpy(data.data() + at, v, sizeof(v));
  }
  json fields = json::array();
  const char* names[4] = {"x", "y", "z", "intensity"};
  for (int k = 0; k < 4; ++k) fields.push_back({{"name", names[k]}, {"offset", 4 * k}, {"type", 7}});  // 7: FLOAT32
  return json{{"timestamp", Time(stamp_ns)}, {"frame_id", frame_id}, {"pose", Pose(ros2::Pose{{0, 0, 0}, {0, 0, 0, 1}})},
              {"point_stride", 16}, {"fields", fields}, {"data", Base64(data)}}
      .dump();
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
const char* const kPointCloudSchema = R"({"title":"foxglove.PointCloud","type":"object","properties":{)"
                                      R"("timestamp":{"type":"object"},"frame_id":{"type":"string"},"pose":{"type":"object"},)"
                                      R"("point_stride":{"type":"integer"},"fields":{"type":"array"},)"
                                      R"("data":{"type":"string","contentEncoding":"base64"}}})";

}  // namespace v2v::runtime
