#include "perception/rate_plot_inputs.h"

#include <algorithm>
#include <nlohmann/json.hpp>

#include "core/atomic_file.h"

namespace v2v::perception {

StatusOr<RateCurves> RateCurvesOfEvalFiles(const std::vector<std::string>& inputs, const std::string& metric) {
  RateCurves c;
  for (const std::string& in : inputs) {
    const size_t eq = in.find('=');
    if (eq == std::string::npos || eq == 0) return InvalidArgumentError("expected SERIES[:LABEL]=FILE, got " + in);
    std::string name = in.substr(0, eq), label;
    const std::string file = in.substr(eq + 1);
    const size_t colon = name.find(':');
    if (colon != std::string::npos) label = name.substr(colon + 1), name = name.substr(0, colon);
    V2V_ASSIGN_OR_RETURN(const std::string text, ReadFile(file));
    const nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
    if (j.is_discarded() || !j.is_object()) return InvalidArgumentError(file + ": not a JSON object");
    if (!j.contains(metric) || !j[metric].is_number()) return InvalidArgumentError(file + " has no " + metric);
    const double acc = j[metric].get<double>();
    if (!j.contains("codec")) {
      c.references.push_back({name, acc});
      continue;
    }
    if (!j["codec"].is_object() || !j["codec"].contains("bytes_per_message") || !j["codec"]["bytes_per_message"].is_number())
      return InvalidArgumentError(file + ": codec.bytes_per_message missing");
    auto it = std::find_if(c.series.begin(), c.series.end(), [&](const RateSeries& s) { return s.name == name; });
    if (it == c.series.end()) it = c.series.insert(c.series.end(), RateSeries{name, {}});
    it->points.push_back({j["codec"]["bytes_per_message"].get<double>(), acc, label});
  }
  return c;
}

}  // namespace v2v::perception
