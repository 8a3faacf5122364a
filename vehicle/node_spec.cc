#include "vehicle/node_spec.h"

#include <cctype>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <limits>
#include <set>
#include <type_traits>
#include <utility>
#include <variant>

#include "core/atomic_file.h"
#include "core/number_list.h"
#include "vehicle/node_settings.h"

namespace v2v::vehicle {
namespace {

using nlohmann::json;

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

// Reads the keys of `obj` that `settings` name; an unknown key or a bad value is an error.
Status ReadObject(const json& obj, const std::string& where, const std::vector<NodeSetting>& settings) {
  if (!obj.is_object())
    return InvalidArgumentError("node spec: " + (where.empty() ? std::string("the spec") : where.substr(0, where.size() - 1)) + " must be an object");
  std::set<std::string> known;
  for (const NodeSetting& setting : settings) {
    known.insert(setting.key);
    auto it = obj.find(setting.key);
    if (it == obj.end()) continue;
    if (!std::visit([&](auto* field) { return ReadValue(*it, *field); }, setting.field))
      return InvalidArgumentError("node spec: " + where + setting.key + " has the wrong type or range: " + it->dump());
  }
  for (auto it = obj.begin(); it != obj.end(); ++it)
    if (known.count(it.key()) == 0 && !(where.empty() && (it.key() == "pipeline" || it.key() == "link")))
      return InvalidArgumentError("node spec: unknown key " + where + it.key());
  return Status::Ok();
}

json ObjectOf(const std::vector<NodeSetting>& settings) {
  json j = json::object();
  for (const NodeSetting& setting : settings) std::visit([&](auto* field) { j[setting.key] = *field; }, setting.field);
  return j;
}

}  // namespace

Status ValidateNodeSpec(const NodeSpec& spec) {
  NodeSpec s = spec;  // the settings bind mutable fields (one list for reading, writing and checking)
  const std::vector<std::pair<std::string, std::vector<NodeSetting>>> groups = {
      {"", TopLevelSettings(s)}, {"pipeline.", PipelineSettings(s.pipeline)}, {"link.", LinkSettings(s.link)}};
  for (const auto& [prefix, settings] : groups)
    for (const NodeSetting& setting : settings) {
      const std::string e = setting.Error(prefix);
      if (!e.empty()) return InvalidArgumentError("node spec: " + e);
    }
  if (s.frames < 1 && s.sensor != "dds") return InvalidArgumentError("node spec: frames must be at least 1 (0, until stopped, is for sensor dds)");
  if (s.sensor == "recording" && s.recording.empty())
    return InvalidArgumentError("sensor recording needs a recording directory (`v2v sim record-sweeps` writes one)");
  if (!s.secure.empty() && (s.sensor == "dds" || !s.ros2_objects.empty()))
    return InvalidArgumentError(std::string(s.sensor == "dds" ? "--sensor dds" : "--ros2-objects") +
                                " and --secure: the fleet permissions grant the v2v topics only, not rt/ topics (docs/security.md)");
  return Status::Ok();
}

std::string NodeSpecToJson(const NodeSpec& spec) {
  NodeSpec s = spec;
  json j = ObjectOf(TopLevelSettings(s));
  j["pipeline"] = ObjectOf(PipelineSettings(s.pipeline));
  j["link"] = ObjectOf(LinkSettings(s.link));
  return j.dump(1);
}

StatusOr<NodeSpec> NodeSpecFromJson(const std::string& text) {
  const json j = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return InvalidArgumentError("node spec: not JSON");
  NodeSpec s;
  V2V_RETURN_IF_ERROR(ReadObject(j, "", TopLevelSettings(s)));
  if (j.contains("pipeline")) V2V_RETURN_IF_ERROR(ReadObject(j["pipeline"], "pipeline.", PipelineSettings(s.pipeline)));
  if (j.contains("link")) V2V_RETURN_IF_ERROR(ReadObject(j["link"], "link.", LinkSettings(s.link)));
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
