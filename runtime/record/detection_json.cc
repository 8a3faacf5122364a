#include "runtime/record/detection_json.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include "runtime/validation.h"

namespace v2v::runtime {
namespace {

using nlohmann::json;

// nlohmann::json writes doubles with 17 significant digits: a float widened to double and
// back is exact.
template <typename T>
bool Get(const json& j, const char* key, T* out) {
  auto it = j.find(key);
  if (it == j.end() || !it->is_number()) return false;
  const double v = it->get<double>();
  if (!std::isfinite(v)) return false;
  *out = static_cast<T>(it->get<T>());
  return true;
}

}  // namespace

std::string DetectionFrameToJson(const DetectionFrame& f) {
  const FrameHeader& h = f.header;
  json dets = json::array();
  for (const Detection& d : f.detections) {
    json w = json::array();
    for (float v : d.waypoints) w.push_back(static_cast<double>(v));
    dets.push_back({{"x", d.x}, {"y", d.y}, {"length", d.length}, {"width", d.width}, {"heading", d.heading}, {"score", d.score},
                    {"waypoints", w}});
  }
  return json{{"sender_id", h.sender_id}, {"seq", h.seq}, {"sweep_start_ns", h.sweep_start_ns},
              {"pose", {{"x", h.pose.x}, {"y", h.pose.y}, {"z", h.pose.z}, {"qw", h.pose.qw}, {"qx", h.pose.qx}, {"qy", h.pose.qy}, {"qz", h.pose.qz}}},
              {"detections", dets}}
      .dump();
}

StatusOr<DetectionFrame> DetectionFrameFromJson(const std::string& text) {
  const json j = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object()) return DataLossError("detection frame: not a JSON object");
  DetectionFrame f;
  FrameHeader& h = f.header;
  const auto pose = j.find("pose");
  if (!Get(j, "sender_id", &h.sender_id) || !Get(j, "seq", &h.seq) || !Get(j, "sweep_start_ns", &h.sweep_start_ns) ||
      pose == j.end() || !pose->is_object() || !Get(*pose, "x", &h.pose.x) || !Get(*pose, "y", &h.pose.y) ||
      !Get(*pose, "z", &h.pose.z) || !Get(*pose, "qw", &h.pose.qw) || !Get(*pose, "qx", &h.pose.qx) ||
      !Get(*pose, "qy", &h.pose.qy) || !Get(*pose, "qz", &h.pose.qz))
    return DataLossError("detection frame: header fields missing or not finite numbers");
  const auto dets = j.find("detections");
  if (dets == j.end() || !dets->is_array()) return DataLossError("detection frame: no detections array");
  const size_t max = ValidationLimits{}.max_detections;
  if (dets->size() > max) return DataLossError("detection frame: more than " + std::to_string(max) + " detections");
  for (const json& d : *dets) {
    Detection x;
    if (!d.is_object() || !Get(d, "x", &x.x) || !Get(d, "y", &x.y) || !Get(d, "length", &x.length) || !Get(d, "width", &x.width) ||
        !Get(d, "heading", &x.heading) || !Get(d, "score", &x.score))
      return DataLossError("detection frame: a detection's fields missing or not finite numbers");
    const auto w = d.find("waypoints");
    if (w == d.end() || !w->is_array() || w->size() != x.waypoints.size())
      return DataLossError("detection frame: a detection needs " + std::to_string(x.waypoints.size()) + " waypoint values");
    for (size_t i = 0; i < x.waypoints.size(); ++i) {
      if (!(*w)[i].is_number() || !std::isfinite((*w)[i].get<double>())) return DataLossError("detection frame: a waypoint is not a finite number");
      x.waypoints[i] = static_cast<float>((*w)[i].get<double>());
    }
    f.detections.push_back(x);
  }
  return f;
}

const char* const kDetectionFrameSchema =
    R"json({"title":"v2v.DetectionFrame","description":"a node's fused detections, receiver frame (idl/v2v_messages.idl)",)json"
    R"json("type":"object","properties":{"sender_id":{"type":"integer"},"seq":{"type":"integer"},)json"
    R"json("sweep_start_ns":{"type":"integer"},"pose":{"type":"object"},"detections":{"type":"array"}}})json";

}  // namespace v2v::runtime
