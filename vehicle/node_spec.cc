#include "vehicle/node_spec.h"

#include <cctype>
#include <cstdio>
#include <utility>

#include "core/atomic_file.h"
#include "core/number_list.h"
#include "core/setting_json.h"
#include "vehicle/node_settings.h"

namespace v2v::vehicle {
namespace {

std::vector<SettingGroup> Groups(NodeSpec& s) {
  return {{"", TopLevelSettings(s)}, {"pipeline", PipelineSettings(s.pipeline)}, {"link", LinkSettings(s.link)}};
}

}  // namespace

Status ValidateNodeSpec(const NodeSpec& spec) {
  NodeSpec s = spec;  // the settings bind mutable fields (one list for reading, writing and checking)
  if (const std::string e = FirstSettingError(Groups(s)); !e.empty()) return InvalidArgumentError("node spec: " + e);
  if (s.frames < 1 && s.sensor != "dds") return InvalidArgumentError("node spec: frames must be at least 1 (0, until stopped, is for sensor dds)");
  if (s.prerender && s.sensor != "sim")
    return InvalidArgumentError("--prerender casts V2V-Sim's sweeps ahead: it needs --sensor sim, not " + s.sensor);
  if (s.sensor == "recording" && s.recording.empty())
    return InvalidArgumentError("sensor recording needs a recording directory (--recording DIR; `v2v sim record-sweeps` writes one)");
  if (!s.secure.empty() && (s.sensor == "dds" || !s.ros2_objects.empty()))
    return InvalidArgumentError(std::string(s.sensor == "dds" ? "--sensor dds" : "--ros2-objects") +
                                " and --secure: the fleet permissions grant the v2v topics only, not rt/ topics (docs/security.md)");
  return Status::Ok();
}

std::string NodeSpecToJson(const NodeSpec& spec) {
  NodeSpec s = spec;
  return SettingGroupsToJson(Groups(s)).dump(1);
}

StatusOr<NodeSpec> NodeSpecFromJson(const std::string& text) {
  NodeSpec s;
  V2V_RETURN_IF_ERROR(ReadSettingGroups(text, "node spec", Groups(s)));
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
