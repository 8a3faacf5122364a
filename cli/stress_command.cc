// `v2v stress`: fleets swept along one axis (channel rate, range, fragment loss, number of
// SDVs, fusion window) for several methods — e.g. the paper's claim that compressed features
// fit a ~25 Mbps channel with 7 SDVs while raw features and LiDAR do not. Each point is one
// real fleet run (`v2v fleet`); the sweep writes stress.json, a markdown table and two plots
// (share of in-range frames fused, and AP@0.7, against the axis; runtime/fleet/fleet_run_summary.h
// reads each report).
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>

#include "cli/commands.h"
#include "core/model_paths.h"
#include "cli/fleet_run.h"
#include "core/atomic_file.h"
#include "perception/line_plot.h"
#include "runtime/fleet/fleet_run_summary.h"

namespace v2v::cli {
namespace {

struct StressArgs {
  vehicle::FleetSpec fleet;
  // Output Fusion (boxes at its val-chosen send threshold) is the baseline the others must beat.
  std::vector<std::string> methods{"v2vnet+codec", "output", "lidar", "v2vnet"};
  std::string axis = "rate";
  std::vector<double> values{3, 6, 12, 25};
  bool from_reports = false;  // rebuild the table and plots from an earlier sweep's reports
  std::string lambda_models = "deploy/models/codec_sweep";  // --axis codec-lambda
};

// The codec model trained with rate-distortion weight `lambda`: `dir/manifest.json` maps
// each λ (as "%g") to a model file relative to `dir`.
std::string LambdaModel(const std::string& dir, double lambda) {
  std::ifstream in(ResolveModelPath(dir) + "/manifest.json");
  const nlohmann::json m = nlohmann::json::parse(in, nullptr, false);
  if (m.is_discarded() || !m.contains("models") || !m["models"].is_object())
    throw CommandError("--axis codec-lambda: no readable " + dir + "/manifest.json with a \"models\" map");
  char key[32];
  std::snprintf(key, sizeof(key), "%g", lambda);
  if (!m["models"].contains(key) || !m["models"][key].is_string()) {
    std::string have;
    for (const auto& [k, v] : m["models"].items()) have += (have.empty() ? "" : ", ") + k;
    throw CommandError("--axis codec-lambda: no model for lambda " + std::string(key) + " in " + dir + " (have " + have + ")");
  }
  return dir + "/" + m["models"][key].get<std::string>();
}

std::atomic<bool> g_stop{false};
extern "C" void OnStressSignal(int) { g_stop.store(true); }

void RunStress(const GlobalOptions& g, const StressArgs& a) {
  namespace fs = std::filesystem;
  const std::string root = a.fleet.out;
  fs::create_directories(root);
  struct sigaction sa {};
  sa.sa_handler = OnStressSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  nlohmann::json points = nlohmann::json::array();
  std::vector<perception::LineSeries> delivered, ap;
  std::ostringstream md;
  struct Axis {
    const char* name;
    const char* unit;
    const char* label;
  };
  static const Axis kAxes[] = {{"rate", "Mbps", "channel rate (Mbps)"}, {"range", "m", "broadcast range (m)"},
                               {"fragment-loss", "", "loss per 1400-byte fragment"}, {"sdvs", "SDVs", "SDVs in the fleet"},
                               {"window", "ms", "fusion window (ms)"}, {"jitter", "ms", "channel access jitter sigma (ms)"},
                               {"codec-lambda", "", "codec lambda (rate-distortion weight)"}};
  const Axis* ax = nullptr;
  for (const Axis& x : kAxes)
    if (a.axis == x.name) ax = &x;
  if (!ax) throw CommandError("unknown --axis " + a.axis);
  md << "| method | " << ax->name << (ax->unit[0] ? std::string(" ") + ax->unit : "") << " | bytes/frame | on air Mbit/s | in-range frames fused | queue drops | late | arrival p50 / p99 ms | "
        "fused/sweep | AP@0.5 | AP@0.7 | deadline misses |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  int k = 0;
  const int total = static_cast<int>(a.methods.size() * a.values.size());
  for (const std::string& method : a.methods) {
    perception::LineSeries ds{method, {}, {}}, as{method, {}, {}};
    for (double value : a.values) {
      if (g_stop.load()) throw CommandError("interrupted");
      vehicle::FleetSpec f = a.fleet;
      f.pipeline.method = method;
      f.link.link = "radio";
      if (a.axis == "rate") f.link.rate_mbps = value;
      if (a.axis == "range") f.link.range_m = value;
      if (a.axis == "fragment-loss") f.link.fragment_loss = value;
      if (a.axis == "sdvs") f.sdvs = static_cast<int>(value);
      if (a.axis == "window") f.link.window_ms = value;
      if (a.axis == "jitter") f.link.jitter_ms = value;
      if (a.axis == "codec-lambda") f.pipeline.options.codec_weights = LambdaModel(a.lambda_models, value);
      char name[96];
      if (a.axis == "rate") std::snprintf(name, sizeof(name), "%s_%gMbps", method.c_str(), value);
      else std::snprintf(name, sizeof(name), "%s_%s%g", method.c_str(), a.axis.c_str(), value);
      f.out = (fs::path(root) / name).string();
      f.topic_suffix = a.fleet.topic_suffix + "_s" + std::to_string(::getpid()) + "_" + std::to_string(k);
      std::printf("\n[stress %d/%d] %s at %s %g %s\n", ++k, total, method.c_str(), ax->name, value, ax->unit);
      if (a.from_reports) std::printf("(from %s/report.json)\n", f.out.c_str());
      std::fflush(stdout);
      FleetOutcome r;
      if (a.from_reports) {
        std::ifstream in(fs::path(f.out) / "report.json");
        r.report = nlohmann::json::parse(in, nullptr, false);
        if (r.report.is_discarded() || !r.report.contains("totals"))
          throw CommandError("--from-reports: no readable " + f.out + "/report.json");
        r.all_ok = r.report["totals"].value("all_ok", false);
      } else {
        r = RunFleetOnce(g, f, &g_stop);
      }
      auto summary = runtime::SummariseFleetRun(r.report);
      if (!summary.ok()) throw CommandError(f.out + "/report.json: " + summary.status().message());
      const runtime::FleetRunSummary& d = *summary;
      nlohmann::json p{{"method", method}, {"axis", a.axis}, {"value", value}, {"sdvs", d.sdvs}, {"bytes_per_frame", d.bytes_per_frame},
                       {"on_air_mbps", d.on_air_mbps}, {"on_time_delivered", d.on_time_share},
                       {"in_range_frames", d.in_range}, {"queue_overflow", d.queue_overflow}, {"lost", d.lost}, {"late", d.late},
                       {"arrival_latency_ms", r.report["totals"]["arrival_latency_ms"]}, {"fused_per_sweep", d.fused_per_sweep},
                       {"ap50", d.ap50}, {"ap70", d.ap70}, {"deadline_miss_rate", d.deadline_miss_rate}, {"all_ok", r.all_ok},
                       {"report", (fs::path(name) / "report.json").string()}};
      points.push_back(p);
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
  nlohmann::json j{{"axis", a.axis}, {"sdvs", a.fleet.sdvs}, {"frames", a.fleet.frames}, {"time_scale", a.fleet.time_scale},
                   {"seed", a.fleet.seed}, {"dds", a.fleet.dds}, {"points", points}};
  Check(WriteFileAtomically((fs::path(root) / "stress.json").string(), j.dump(2) + "\n"));
  Check(WriteFileAtomically((fs::path(root) / "stress.md").string(), md.str()));
  const std::string n = a.axis == "sdvs" ? std::string("") : std::to_string(a.fleet.sdvs) + " SDVs: ";
  Check(perception::WriteLinePlotPng(delivered, n + "frames from senders in range that were fused", ax->label,
                                     "in-range frames fused (%)", (fs::path(root) / "stress_delivered.png").string()));
  Check(perception::WriteLinePlotPng(ap, n + "accuracy", ax->label, "AP@0.7 (%)",
                                     (fs::path(root) / "stress_ap.png").string()));
  std::cout << "\n" << md.str() << "written: " << root << "/stress.{json,md}, stress_delivered.png, stress_ap.png\n";
}

}  // namespace

void AddStressCommand(CLI::App& app, const GlobalOptions& g) {
  auto* cmd = app.add_subcommand("stress", "sweep real fleets along one axis (rate, range, loss, SDVs, window, jitter, codec lambda) for several methods (JSON, table, plots)");
  auto a = std::make_shared<StressArgs>();
  a->fleet.sdvs = 7;
  a->fleet.frames = 30;
  a->fleet.time_scale = 0.08;
  a->fleet.out = "out/stress";
  cmd->add_option("--methods", a->methods, "methods to sweep")->capture_default_str()->delimiter(',')
      ->check(CLI::IsMember({"nofusion", "output", "lidar", "v2vnet", "v2vnet+codec", "v2vnet+quant8", "mixed"}));
  cmd->add_option("--axis", a->axis, "what to sweep: rate (flat Mbps), range (m), fragment-loss, sdvs, window (ms), "
                                     "jitter (ms), codec-lambda (learned codec models of --lambda-models)")
      ->capture_default_str()
      ->check(CLI::IsMember({"rate", "range", "fragment-loss", "sdvs", "window", "jitter", "codec-lambda"}));
  cmd->add_option("--lambda-models", a->lambda_models, "directory whose manifest.json maps lambda to codec models")
      ->capture_default_str();
  cmd->add_option("--values", a->values, "the axis values")->capture_default_str()->delimiter(',')->check(CLI::Range(0.0, 2000.0));
  cmd->add_option("--rate-mbps", a->fleet.link.rate_mbps, "flat channel rate for the other axes (default: the distance table)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--sdvs", a->fleet.sdvs, "SDVs per fleet")->capture_default_str()->check(CLI::Range(2, 64));
  cmd->add_option("--frames", a->fleet.frames, "sweeps per fleet")->capture_default_str()->check(CLI::PositiveNumber);
  cmd->add_option("--time-scale", a->fleet.time_scale, "sim seconds per wall second")->capture_default_str()->check(CLI::Range(0.01, 100.0));
  cmd->add_option("--seed", a->fleet.seed, "scenario")->capture_default_str();
  cmd->add_option("--dds", a->fleet.dds, "cyclone, fastdds or mixed")->capture_default_str()->check(CLI::IsMember({"cyclone", "fastdds", "mixed"}));
  cmd->add_option("--out", a->fleet.out, "output directory")->capture_default_str();
  cmd->add_option("--window-ms", a->fleet.link.window_ms, "fusion deadline after the sweep start, ms")->capture_default_str()->check(CLI::Range(100.0, 1000.0));
  cmd->add_option("--fragment-loss", a->fleet.link.fragment_loss, "flat loss per 1400-byte fragment")->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--range", a->fleet.link.range_m, "broadcast range, m")->check(CLI::Range(1.0, 2000.0));
  cmd->add_flag("--from-reports", a->from_reports, "do not run: rebuild stress.json, the table and plots from the reports in --out");
  cmd->add_option("--backbone", a->fleet.pipeline.options.backbone_weights, "single-vehicle network")->capture_default_str();
  cmd->add_option("--fusion-weights", a->fleet.pipeline.options.fusion_weights, "V2VNet weights")->capture_default_str();
  cmd->add_option("--codec-weights", a->fleet.pipeline.options.codec_weights, "codec weights")->capture_default_str();
  cmd->add_option("--lidar-weights", a->fleet.pipeline.options.lidar_weights, "LiDAR Fusion's detector (empty: the single-vehicle network)")
      ->capture_default_str();
  cmd->callback([&g, a] { RunStress(g, *a); });
}

}  // namespace v2v::cli
