#include "vehicle/stress_sweep.h"

#include <cstdio>
#include <filesystem>
#include <sstream>

#include "core/atomic_file.h"
#include "core/model_paths.h"
#include "core/setting_json.h"
#include "perception/line_plot.h"
#include "runtime/fleet/fleet_run_summary.h"

namespace v2v::vehicle {
namespace {

namespace fs = std::filesystem;

const StressAxis* FindAxis(const std::string& name) {
  for (const StressAxis& a : kStressAxes)
    if (name == a.name) return &a;
  return nullptr;
}

// The codec model trained with rate-distortion weight `lambda`: `dir/manifest.json` maps
// each lambda (as "%g") to a model file relative to `dir`.
StatusOr<std::string> LambdaModel(const std::string& dir, double lambda) {
  auto text = ReadFile(ResolveModelPath(dir) + "/manifest.json");
  const nlohmann::json m = text.ok() ? nlohmann::json::parse(*text, nullptr, false) : nlohmann::json();
  if (m.is_discarded() || !m.is_object() || !m.contains("models") || !m["models"].is_object())
    return NotFoundError("--axis codec-lambda: no readable " + dir + "/manifest.json with a \"models\" map");
  char key[32];
  std::snprintf(key, sizeof(key), "%g", lambda);
  if (!m["models"].contains(key) || !m["models"][key].is_string()) {
    std::string have;
    for (const auto& [k, v] : m["models"].items()) have += (have.empty() ? "" : ", ") + k;
    return NotFoundError("--axis codec-lambda: no model for lambda " + std::string(key) + " in " + dir + " (have " + have + ")");
  }
  return dir + "/" + m["models"][key].get<std::string>();
}

std::string PointName(const std::string& axis, const std::string& method, double value) {
  char name[96];
  if (axis == "rate") std::snprintf(name, sizeof(name), "%s_%gMbps", method.c_str(), value);
  else std::snprintf(name, sizeof(name), "%s_%s%g", method.c_str(), axis.c_str(), value);
  return name;
}

}  // namespace

std::vector<Setting> StressSettings(StressSweepOptions& o) {
  std::vector<std::string> axes;
  for (const StressAxis& a : kStressAxes) axes.push_back(a.name);
  return {
      Setting("methods", "--methods", "methods to sweep", &o.methods).OneOf(aggregation::MethodNames()),
      Setting("axis", "--axis",
              "what to sweep: rate (flat Mbps), range (m), fragment-loss, sdvs, window (ms), jitter (ms), codec-lambda (learned codec "
              "models of --lambda-models)",
              &o.axis)
          .OneOf(axes),
      Setting("values", "--values", "the axis values", &o.values).Range(0, 2000),
      Setting("lambda_models", "--lambda-models", "directory whose manifest.json maps lambda to codec models", &o.lambda_models),
  };
}

StatusOr<FleetSpec> StressPointSpec(const StressSweepOptions& o, const std::string& method, double value, int index) {
  if (FindAxis(o.axis) == nullptr) return InvalidArgumentError("unknown --axis " + o.axis);
  FleetSpec f = o.fleet;
  f.pipeline.method = method;
  f.link.link = "radio";
  if (o.axis == "rate") f.link.rate_mbps = value;
  if (o.axis == "range") f.link.range_m = value;
  if (o.axis == "fragment-loss") f.link.fragment_loss = value;
  if (o.axis == "sdvs") f.sdvs = static_cast<int>(value);
  if (o.axis == "window") f.link.window_ms = value;
  if (o.axis == "jitter") f.link.jitter_ms = value;
  if (o.axis == "codec-lambda") {
    V2V_ASSIGN_OR_RETURN(f.pipeline.options.codec_weights, LambdaModel(o.lambda_models, value));
  }
  f.out = (fs::path(o.fleet.out) / PointName(o.axis, method, value)).string();
  f.topic_suffix = o.fleet.topic_suffix + "_s" + o.run_tag + "_" + std::to_string(index);
  return f;
}

StatusOr<nlohmann::json> ReadStressPointReport(const FleetSpec& point) {
  const std::string path = point.out + "/report.json";
  auto text = ReadFile(path);
  const nlohmann::json j = text.ok() ? nlohmann::json::parse(*text, nullptr, false) : nlohmann::json();
  if (j.is_discarded() || !j.is_object() || !j.contains("totals")) return NotFoundError("--from-reports: no readable " + path);
  return j;
}

StatusOr<std::string> RunStressSweep(const StressSweepOptions& o, const StressFleetRunner& run) {
  StressSweepOptions checked = o;  // the settings bind mutable fields
  if (const std::string e = FirstSettingError(StressSettings(checked)); !e.empty()) return InvalidArgumentError("stress: " + e);
  const StressAxis* ax = FindAxis(o.axis);
  if (ax == nullptr) return InvalidArgumentError("unknown --axis " + o.axis);
  const fs::path root = o.fleet.out;
  std::error_code ec;
  fs::create_directories(root, ec);
  if (ec) return IoError("cannot create " + root.string() + ": " + ec.message());
  nlohmann::json points = nlohmann::json::array();
  std::vector<perception::LineSeries> delivered, ap;
  std::ostringstream md;
  md << "| method | " << ax->name << (ax->unit[0] ? std::string(" ") + ax->unit : "")
     << " | bytes/frame | on air Mbit/s | in-range frames fused | queue drops | late | arrival p50 / p99 ms | "
        "fused/sweep | AP@0.5 | AP@0.7 | deadline misses |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  int k = 0;
  const int total = static_cast<int>(o.methods.size() * o.values.size());
  for (const std::string& method : o.methods) {
    perception::LineSeries ds{method, {}, {}}, as{method, {}, {}};
    for (double value : o.values) {
      V2V_ASSIGN_OR_RETURN(const FleetSpec f, StressPointSpec(o, method, value, k));
      V2V_ASSIGN_OR_RETURN(const nlohmann::json report, run(f, k++, total));
      auto summary = runtime::SummariseFleetRun(report);
      if (!summary.ok()) return InvalidArgumentError(f.out + "/report.json: " + summary.status().message());
      const runtime::FleetRunSummary& d = *summary;
      points.push_back({{"method", method}, {"axis", o.axis}, {"value", value}, {"sdvs", d.sdvs}, {"bytes_per_frame", d.bytes_per_frame},
                        {"on_air_mbps", d.on_air_mbps}, {"on_time_delivered", d.on_time_share}, {"in_range_frames", d.in_range},
                        {"queue_overflow", d.queue_overflow}, {"lost", d.lost}, {"late", d.late},
                        {"arrival_latency_ms", report["totals"]["arrival_latency_ms"]}, {"fused_per_sweep", d.fused_per_sweep},
                        {"ap50", d.ap50}, {"ap70", d.ap70}, {"deadline_miss_rate", d.deadline_miss_rate}, {"all_ok", d.all_ok},
                        {"report", (fs::path(PointName(o.axis, method, value)) / "report.json").string()}});
      char line[512];
      std::snprintf(line, sizeof(line), "| %s | %g | %.0f | %.1f | %.1f %% | %llu | %llu | %.1f / %.1f | %.2f | %.1f | %.1f | %.2f %% |\n",
                    method.c_str(), value, d.bytes_per_frame, d.on_air_mbps, 100 * d.on_time_share,
                    static_cast<unsigned long long>(d.queue_overflow), static_cast<unsigned long long>(d.late), d.arrival_p50_ms,
                    d.arrival_p99_ms, d.fused_per_sweep, d.ap50, d.ap70, 100 * d.deadline_miss_rate);
      md << line;
      ds.x.push_back(value), ds.y.push_back(100 * d.on_time_share);
      as.x.push_back(value), as.y.push_back(d.ap70);
    }
    delivered.push_back(ds);
    ap.push_back(as);
  }
  StressSweepOptions settings_of = o;  // the settings bind mutable fields
  const nlohmann::json j{{"axis", o.axis}, {"sdvs", o.fleet.sdvs}, {"frames", o.fleet.frames}, {"time_scale", o.fleet.time_scale},
                         {"seed", o.fleet.seed}, {"dds", o.fleet.dds}, {"points", points},
                         {"options", SettingsToJson(StressSettings(settings_of))},
                         {"fleet", nlohmann::json::parse(FleetSpecToJson(o.fleet))}};
  V2V_RETURN_IF_ERROR(WriteFileAtomically((root / "stress.json").string(), j.dump(2) + "\n"));
  V2V_RETURN_IF_ERROR(WriteFileAtomically((root / "stress.md").string(), md.str()));
  const std::string n = o.axis == "sdvs" ? std::string("") : std::to_string(o.fleet.sdvs) + " SDVs: ";
  V2V_RETURN_IF_ERROR(perception::WriteLinePlotPng(delivered, n + "frames from senders in range that were fused", ax->label,
                                                   "in-range frames fused (%)", (root / "stress_delivered.png").string()));
  V2V_RETURN_IF_ERROR(perception::WriteLinePlotPng(ap, n + "accuracy", ax->label, "AP@0.7 (%)", (root / "stress_ap.png").string()));
  return md.str();
}

}  // namespace v2v::vehicle
