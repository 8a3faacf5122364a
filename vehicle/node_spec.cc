#include "vehicle/node_spec.h"

#include <cctype>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <limits>
#include <set>
#include <sstream>
#include <type_traits>

#include "core/atomic_file.h"
#include "core/number_list.h"

namespace v2v::vehicle {
namespace {

using nlohmann::json;

// Every field of the spec, by its key, for writing and for reading (one list for both).
template <typename F>
void VisitPipeline(PipelineSpec& p, F&& f) {
  f("method", p.method);
  f("sync_triggers", p.sync_triggers);
  f("threads", p.options.threads);
  f("backbone_weights", p.options.backbone_weights);
  f("fusion_weights", p.options.fusion_weights);
  f("v2vnet_backbone_weights", p.options.v2vnet_backbone_weights);
  f("codec_weights", p.options.codec_weights);
  f("lidar_weights", p.options.lidar_weights);
  f("draco_bits", p.options.draco_bits);
  f("output_min_score", p.options.output_min_score);
  f("output_nms_iou", p.options.output_nms_iou);
  f("z_channels", p.options.z_channels);
}

template <typename F>
void VisitLink(LinkSpec& l, F&& f) {
  f("link", l.link);
  f("rate_scale", l.rate_scale);
  f("rate_mbps", l.rate_mbps);
  f("range_m", l.range_m);
  f("fragment_loss", l.fragment_loss);
  f("jitter_ms", l.jitter_ms);
  f("window_ms", l.window_ms);
}

template <typename F>
void VisitNode(NodeSpec& s, F&& f) {
  f("config", s.config);
  f("seed", s.seed);
  f("id", s.id);
  f("fleet", s.fleet);
  f("first_frame", s.first_frame);
  f("frames", s.frames);
  f("epoch_ns", s.epoch_ns);
  f("time_scale", s.time_scale);
  f("dds", s.dds);
  f("domain", s.domain);
  f("dds_config", s.dds_config);
  f("payload_bytes", s.payload_bytes);
  f("metrics", s.metrics);
  f("topic_suffix", s.topic_suffix);
  f("writer_registry", s.writer_registry);
  f("secure", s.secure);
  f("ros2_objects", s.ros2_objects);
  f("ros2_min_score", s.ros2_min_score);
  f("sensor", s.sensor);
  f("recording", s.recording);
  f("record_sweeps", s.record_sweeps);
  f("mcap", s.mcap);
  f("cloud_topic", s.cloud_topic);
  f("odometry_topic", s.odometry_topic);
  f("footprint_length_m", s.footprint_length_m);
  f("footprint_width_m", s.footprint_width_m);
  f("sensor_period_ms", s.sensor_period_ms);
}

// One value of the expected JSON type; integers must be integers and fit.
template <typename T>
bool ReadValue(const json& v, T& out) {
  if constexpr (std::is_same_v<T, bool>) {
    if (!v.is_boolean()) return false;
    out = v.get<bool>();
  } else if constexpr (std::is_same_v<T, std::string>) {
    if (!v.is_string()) return false;
    out = v.get<std::string>();
  } else if constexpr (std::is_floating_point_v<T>) {
    if (!v.is_number()) return false;
    out = v.get<T>();
  } else if constexpr (std::is_integral_v<T>) {
    if (!v.is_number_integer()) return false;
    if (std::is_unsigned_v<T> && v.is_number_integer() && !v.is_number_unsigned()) return false;
    if (v.is_number_unsigned() ? v.get<uint64_t>() > static_cast<uint64_t>(std::numeric_limits<T>::max())
                               : (v.get<int64_t>() < static_cast<int64_t>(std::numeric_limits<T>::min()) ||
                                  v.get<int64_t>() > static_cast<int64_t>(std::numeric_limits<T>::max())))
      return false;
    out = v.get<T>();
  } else {  // std::vector<uint32_t>
    if (!v.is_array()) return false;
    out.clear();
    for (const json& e : v) {
      typename T::value_type x{};
      if (!ReadValue(e, x)) return false;
      out.push_back(x);
    }
  }
  return true;
}

// Reads the keys of `obj` that `visit` names; an unknown key or a bad value is an error.
template <typename S, typename V>
Status ReadObject(const json& obj, const std::string& where, S& s, V&& visit) {
  if (!obj.is_object())
    return InvalidArgumentError("node spec: " + (where.empty() ? std::string("the spec") : where.substr(0, where.size() - 1)) + " must be an object");
  std::set<std::string> known;
  Status status;
  visit(s, [&](const char* key, auto& field) {
    known.insert(key);
    auto it = obj.find(key);
    if (it == obj.end() || !status.ok()) return;
    if (!ReadValue(*it, field)) status = InvalidArgumentError("node spec: " + where + key + " has the wrong type or range: " + it->dump());
  });
  V2V_RETURN_IF_ERROR(status);
  for (auto it = obj.begin(); it != obj.end(); ++it)
    if (known.count(it.key()) == 0 && !(where.empty() && (it.key() == "pipeline" || it.key() == "link")))
      return InvalidArgumentError("node spec: unknown key " + where + it.key());
  return Status::Ok();
}

bool IsOneOf(const std::string& v, std::initializer_list<const char*> options) {
  for (const char* o : options)
    if (v == o) return true;
  return false;
}

Status Range(const char* key, double v, double lo, double hi) {
  if (v >= lo && v <= hi) return Status::Ok();
  std::ostringstream s;
  s << "node spec: " << key << " must be in [" << lo << ", " << hi << "], got " << v;
  return InvalidArgumentError(s.str());
}

}  // namespace

Status ValidateNodeSpec(const NodeSpec& s) {
  if (!IsOneOf(s.pipeline.method, {"synthetic", "nofusion", "output", "lidar", "v2vnet", "v2vnet+codec", "v2vnet+quant8", "mixed"}))
    return InvalidArgumentError("node spec: unknown method '" + s.pipeline.method + "'");
  if (!IsOneOf(s.dds, {"cyclone", "fastdds"})) return InvalidArgumentError("node spec: dds must be cyclone or fastdds, got '" + s.dds + "'");
  if (!IsOneOf(s.sensor, {"sim", "dds", "recording"}))
    return InvalidArgumentError("node spec: sensor must be sim, dds or recording, got '" + s.sensor + "'");
  if (!IsOneOf(s.link.link, {"ideal", "radio", "trace"}))
    return InvalidArgumentError("node spec: link must be ideal, radio or trace, got '" + s.link.link + "'");
  V2V_RETURN_IF_ERROR(Range("first_frame", s.first_frame, 0, 1e9));
  V2V_RETURN_IF_ERROR(Range("frames", s.frames, s.sensor == "dds" ? 0 : 1, 1e9));
  V2V_RETURN_IF_ERROR(Range("time_scale", s.time_scale, 0.01, 100));
  V2V_RETURN_IF_ERROR(Range("domain", s.domain, 0, 230));
  V2V_RETURN_IF_ERROR(Range("payload_bytes", static_cast<double>(s.payload_bytes), 1, 4 << 20));
  V2V_RETURN_IF_ERROR(Range("ros2_min_score", s.ros2_min_score, 0, 1));
  V2V_RETURN_IF_ERROR(Range("footprint_length_m", s.footprint_length_m, 0.1, 100));
  V2V_RETURN_IF_ERROR(Range("footprint_width_m", s.footprint_width_m, 0.1, 100));
  V2V_RETURN_IF_ERROR(Range("sensor_period_ms", s.sensor_period_ms, 10, 1000));
  V2V_RETURN_IF_ERROR(Range("pipeline.threads", s.pipeline.options.threads, 1, 64));
  V2V_RETURN_IF_ERROR(Range("pipeline.draco_bits", s.pipeline.options.draco_bits, 1, 30));
  V2V_RETURN_IF_ERROR(Range("pipeline.output_min_score", s.pipeline.options.output_min_score, 0, 0.99));
  V2V_RETURN_IF_ERROR(Range("pipeline.output_nms_iou", s.pipeline.options.output_nms_iou, 0.01, 0.99));
  V2V_RETURN_IF_ERROR(Range("link.rate_scale", s.link.rate_scale, 1e-6, 1e6));
  V2V_RETURN_IF_ERROR(Range("link.window_ms", s.link.window_ms, 100, 1000));
  if (s.link.rate_mbps != 0) V2V_RETURN_IF_ERROR(Range("link.rate_mbps", s.link.rate_mbps, 1e-6, 1e6));
  if (s.link.range_m != 0) V2V_RETURN_IF_ERROR(Range("link.range_m", s.link.range_m, 1, 2000));
  if (s.link.fragment_loss != -1) V2V_RETURN_IF_ERROR(Range("link.fragment_loss", s.link.fragment_loss, 0, 1));
  if (s.link.jitter_ms != -1) V2V_RETURN_IF_ERROR(Range("link.jitter_ms", s.link.jitter_ms, 0, 1000));
  for (const std::string* topic : {&s.cloud_topic, &s.odometry_topic, &s.ros2_objects}) {
    if (topic == &s.ros2_objects && topic->empty()) continue;
    const std::string e = Ros2TopicNameError(*topic);
    if (!e.empty()) return InvalidArgumentError("node spec: " + e);
  }
  if (s.sensor == "recording" && s.recording.empty())
    return InvalidArgumentError("sensor recording needs a recording directory (`v2v sim record-sweeps` writes one)");
  if (!s.secure.empty() && (s.sensor == "dds" || !s.ros2_objects.empty()))
    return InvalidArgumentError(std::string(s.sensor == "dds" ? "--sensor dds" : "--ros2-objects") +
                                " and --secure: the fleet permissions grant the v2v topics only, not rt/ topics (docs/security.md)");
  return Status::Ok();
}

std::string NodeSpecToJson(const NodeSpec& spec) {
  NodeSpec s = spec;  // the visitors take mutable references (one list for reading and writing)
  json j, p, l;
  VisitNode(s, [&](const char* key, const auto& v) { j[key] = v; });
  VisitPipeline(s.pipeline, [&](const char* key, const auto& v) { p[key] = v; });
  VisitLink(s.link, [&](const char* key, const auto& v) { l[key] = v; });
  j["pipeline"] = p;
  j["link"] = l;
  return j.dump(1);
}

StatusOr<NodeSpec> NodeSpecFromJson(const std::string& text) {
  const json j = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return InvalidArgumentError("node spec: not JSON");
  NodeSpec s;
  V2V_RETURN_IF_ERROR(ReadObject(j, "", s, [](NodeSpec& n, auto&& f) { VisitNode(n, f); }));
  if (j.is_object() && j.contains("pipeline"))
    V2V_RETURN_IF_ERROR(ReadObject(j["pipeline"], "pipeline.", s.pipeline, [](PipelineSpec& n, auto&& f) { VisitPipeline(n, f); }));
  if (j.is_object() && j.contains("link"))
    V2V_RETURN_IF_ERROR(ReadObject(j["link"], "link.", s.link, [](LinkSpec& n, auto&& f) { VisitLink(n, f); }));
  V2V_RETURN_IF_ERROR(ValidateNodeSpec(s));
  return s;
}

StatusOr<NodeSpec> ReadNodeSpec(const std::string& path) {
  V2V_ASSIGN_OR_RETURN(const std::string text, ReadFile(path));
  auto s = NodeSpecFromJson(text);
  if (!s.ok()) return Status(s.status().code(), path + ": " + s.status().message());
  return s;
}

std::string Ros2TopicNameError(const std::string& name) {
  const std::string bad = "not a ROS 2 topic name (want /a/b_c, tokens of letters, digits, _): " + name;
  if (name.size() < 2 || name[0] != '/' || name.back() == '/') return bad;
  bool token_start = true;
  for (size_t i = 1; i < name.size(); ++i) {
    const char c = name[i];
    if (c == '/') {
      if (token_start) return bad;
      token_start = true;
      continue;
    }
    const bool alnum = std::isalnum(static_cast<unsigned char>(c)) || c == '_';
    if (!alnum || (token_start && std::isdigit(static_cast<unsigned char>(c)))) return bad;
    token_start = false;
  }
  return "";
}

StatusOr<std::pair<double, double>> ParseFootprint(const std::string& s) {
  double l = 0, w = 0;
  char x = 0, extra = 0;
  if (std::sscanf(s.c_str(), "%lf%c%lf%c", &l, &x, &w, &extra) != 3 || x != 'x' || !(l > 0 && w > 0 && l < 100 && w < 100))
    return InvalidArgumentError("--footprint wants LENGTHxWIDTH in metres (e.g. 4.8x2.0), got '" + s + "'");
  return std::make_pair(l, w);
}

StatusOr<std::vector<uint32_t>> ParseVehicleIds(const std::string& s) {
  auto values = ParseUnsignedList(s, 0xffffffffu, /*skip_empty=*/true);
  if (!values.ok()) return InvalidArgumentError("bad vehicle id: " + values.status().message());
  return std::vector<uint32_t>(values->begin(), values->end());
}

}  // namespace v2v::vehicle
