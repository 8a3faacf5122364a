#include "aggregation/method.h"

#include <algorithm>
#include <iterator>

#include "sim/random.h"

namespace v2v::aggregation {

const MethodInfo& Info(Method m) { return kMethods[static_cast<size_t>(m)]; }

std::string MethodNameList() {
  std::string s;
  for (const MethodInfo& m : kMethods) s += (s.empty() ? "" : ", ") + std::string(m.name);
  return s;
}

std::vector<std::string> MethodNames() {
  std::vector<std::string> names;
  for (const MethodInfo& m : kMethods) names.push_back(m.name);
  return names;
}

StatusOr<std::vector<std::string>> ParseMethodList(const std::string& text) {
  if (text == "all") return std::vector<std::string>{"nofusion", "output", "lidar", "v2vnet", "v2vnet+codec"};
  std::vector<std::string> names;
  size_t start = 0;
  while (start <= text.size()) {
    const size_t end = std::min(text.find(',', start), text.size());
    const std::string name = text.substr(start, end - start);
    if (!name.empty()) {
      V2V_RETURN_IF_ERROR(ParseMethod(name).status());
      names.push_back(name);
    }
    start = end + 1;
  }
  if (names.empty()) return InvalidArgumentError("no method in '" + text + "' (" + MethodNameList() + ", or all)");
  return names;
}

StatusOr<Method> ParseMethod(const std::string& name) {
  for (const MethodInfo& m : kMethods)
    if (name == m.name) return m.method;
  return InvalidArgumentError("unknown method '" + name + "' (" + MethodNameList() + ")");
}

bool Uses(Method m, Method part) {
  return m == part || (m == Method::kMixed && (part == Method::kLidar || part == Method::kV2VNetCodec || part == Method::kOutput));
}

Method MixedChoice(uint64_t scene_seed, int actor, int frame) {
  static constexpr Method kChoices[] = {Method::kLidar, Method::kV2VNetCodec, Method::kOutput};
  return kChoices[sim::HashSeed(scene_seed, {0x313, static_cast<uint64_t>(actor), static_cast<uint64_t>(frame)}) % 3];
}

runtime::Detection ToWire(const perception::ScoredDetection& d) {
  runtime::Detection w;
  w.x = static_cast<float>(d.box.center.x());
  w.y = static_cast<float>(d.box.center.y());
  w.length = static_cast<float>(d.box.length);
  w.width = static_cast<float>(d.box.width);
  w.heading = static_cast<float>(d.box.heading);
  w.score = static_cast<float>(d.score);
  for (int i = 0; i < kNumWaypoints; ++i) {
    w.waypoints[static_cast<size_t>(2 * i)] = static_cast<float>(d.forecast.waypoints[static_cast<size_t>(i)].x());
    w.waypoints[static_cast<size_t>(2 * i + 1)] = static_cast<float>(d.forecast.waypoints[static_cast<size_t>(i)].y());
  }
  return w;
}

perception::ScoredDetection FromWire(const runtime::Detection& w) {
  perception::ScoredDetection d;
  d.box = RotatedBox{Eigen::Vector2d(w.x, w.y), w.length, w.width, w.heading};
  d.score = w.score;
  for (int i = 0; i < kNumWaypoints; ++i)
    d.forecast.waypoints[static_cast<size_t>(i)] =
        Eigen::Vector2d(w.waypoints[static_cast<size_t>(2 * i)], w.waypoints[static_cast<size_t>(2 * i + 1)]);
  return d;
}

}  // namespace v2v::aggregation
