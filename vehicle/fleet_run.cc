#include "vehicle/fleet_run.h"

#include <unistd.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>

#include "core/atomic_file.h"
#include "core/host_cpu.h"
#include "runtime/fleet/fleet_launcher.h"
#include "runtime/transport/security.h"
#include "sim/scene.h"
#include "sim/sdv_selection.h"
#include "vehicle/experiment_config.h"
#include "vehicle/fleet_results.h"
#include "vehicle/fleet_scorer.h"

namespace v2v::vehicle {
namespace {

namespace fs = std::filesystem;

// The fleet PKI in `dir` with an identity for every SDV, made (or extended: the script keeps
// an existing CA) with the PKI script where one is missing. Returns the absolute directory,
// since nodes may run elsewhere (network namespaces).
StatusOr<std::string> EnsureFleetPki(const FleetSpec& f, const std::vector<uint32_t>& sdvs, const FleetRunCallbacks& cb) {
  const std::string& dir = f.secure_pki;
  auto complete = [&] {
    if (!runtime::FleetPkiIdentity(dir, "observer").ok()) return false;
    for (uint32_t id : sdvs)
      if (!runtime::FleetPkiIdentity(dir, "vehicle_" + std::to_string(id)).ok()) return false;
    return true;
  };
  if (!complete()) {
    if (f.pki_script.empty() || ::access(f.pki_script.c_str(), X_OK) != 0)
      return FailedPreconditionError("--secure: " + dir + " lacks identities and " + f.pki_script + " is not available to make them");
    std::string ids;
    for (uint32_t id : sdvs) ids += (ids.empty() ? "" : ",") + std::to_string(id);
    if (cb.log) cb.log("fleet: making the fleet PKI in " + dir + " (vehicles " + ids + ", observer)");
    const std::string cmd = "bash '" + f.pki_script + "' '" + dir + "' " + ids + " >/dev/null";
    if (std::system(cmd.c_str()) != 0 || !complete()) return FailedPreconditionError("--secure: could not make the fleet PKI (" + cmd + ")");
  }
  char resolved[PATH_MAX];
  if (::realpath(dir.c_str(), resolved) == nullptr) return IoError("--secure: cannot resolve " + dir);
  return std::string(resolved);
}

Status ParseFaults(const FleetSpec& f, runtime::FleetOptions& o) {
  for (const std::string& k : f.kills) {
    size_t index = 0;
    double s = 0;
    char extra = 0;
    if (std::sscanf(k.c_str(), "%zu:%lf%c", &index, &s, &extra) != 2 || !(s >= 0))
      return InvalidArgumentError("--kill expects INDEX:SECONDS, got '" + k + "'");
    o.kill_after.emplace_back(index, s);
  }
  for (const std::string& k : f.stalls) {
    runtime::FleetOptions::Stall st;
    char extra = 0;
    if (std::sscanf(k.c_str(), "%zu:%lf:%lf%c", &st.index, &st.at_s, &st.for_s, &extra) != 3 || !(st.at_s >= 0) || !(st.for_s > 0))
      return InvalidArgumentError("--stall expects INDEX:AT_SECONDS:FOR_SECONDS, got '" + k + "'");
    o.stalls.push_back(st);
  }
  for (const std::string& k : f.skews) {
    size_t index = 0;
    double ms = 0;
    char extra = 0;
    if (std::sscanf(k.c_str(), "%zu:%lf%c", &index, &ms, &extra) != 2 || !(std::abs(ms) <= 10'000))
      return InvalidArgumentError("--skew expects INDEX:MILLISECONDS (|ms| <= 10000), got '" + k + "'");
    o.clock_skew_ms.emplace_back(index, ms);
  }
  return Status::Ok();
}

}  // namespace

NodeSpec FleetNodeSpec(const FleetSpec& f, const runtime::NodeLaunch& l, const std::string& pki) {
  NodeSpec s;
  s.config = f.config;
  s.pipeline = f.pipeline;
  s.link = f.link;
  s.seed = f.seed;
  s.id = l.id;
  s.fleet = l.fleet;
  s.first_frame = f.first_frame;
  s.frames = f.frames;
  s.prerender = f.prerender;
  s.epoch_ns = l.epoch_unix_ns;
  s.time_scale = f.time_scale;
  s.dds = l.vendor;
  s.dds_config = f.dds_config;
  s.payload_bytes = f.payload_bytes;
  s.metrics = l.metrics_path;
  s.topic_suffix = f.topic_suffix;
  s.writer_registry = l.writer_registry_dir;
  s.secure = pki;
  s.ros2_objects = l.ros2_objects_topic;
  s.mcap = l.mcap_path;
  return s;
}

StatusOr<FleetOutcome> RunFleetSpec(const FleetSpec& f, const std::atomic<bool>* interrupt, const FleetRunCallbacks& cb) {
  V2V_ASSIGN_OR_RETURN(ExperimentConfig config, LoadExperimentConfig(f.config));
  if (f.pipeline.sync_triggers) config.sim.sdv.max_trigger_offset_s = 0;
  if (f.first_frame < 0 || f.frames < 1 || f.first_frame + f.frames > config.sim.NumFrames())
    return InvalidArgumentError("--first-frame + --frames must be at most " + std::to_string(config.sim.NumFrames()));
  if (f.node_binary.empty()) return InvalidArgumentError("fleet: no node binary");
  V2V_RETURN_IF_ERROR(ValidateFleetSpec(f));
  const sim::Scene scene = sim::GenerateScene(config.sim, f.seed);
  runtime::FleetOptions o;
  for (int id : sim::NearestSdvs(scene, f.first_frame, f.sdvs)) o.sdvs.push_back(static_cast<uint32_t>(id));
  if (static_cast<int>(o.sdvs.size()) < f.sdvs && cb.log)
    cb.log("fleet: only " + std::to_string(o.sdvs.size()) + " SDV candidates within 70 m at frame " + std::to_string(f.first_frame));
  V2V_RETURN_IF_ERROR(ParseFaults(f, o));
  o.seed = f.seed;
  o.first_frame = f.first_frame;
  o.num_frames = f.frames;
  o.sweep_period_ns = config.sim.FramePeriodNs();
  o.time_scale = f.time_scale;
  // Real pipelines load three networks and a ray caster per process before the epoch.
  const bool synthetic = f.pipeline.method == "synthetic";
  // Pre-rendering casts every node's sweeps before the epoch, the nodes sharing the host's
  // cores: 4.1 ms of wall time per sweep of the fleet measured on 2 cores (the main job:
  // 5 x 204 sweeps in 4.2 s); 5 ms leaves room for the model loads beside it.
  const double prerender_s =
      f.prerender && f.frames <= kMaxPrerenderedSweeps
          ? 0.005 * static_cast<double>(o.sdvs.size()) * static_cast<double>(f.frames + config.grid.past_sweeps - 1)
          : 0.0;
  o.startup_s = f.startup_s > 0 ? f.startup_s : (synthetic ? 3.0 : 5.0 + 1.5 * static_cast<double>(o.sdvs.size()) + prerender_s);
  o.method = f.pipeline.method;
  o.dds = f.dds;
  o.payload_bytes = static_cast<size_t>(f.payload_bytes);
  o.link = f.link.link;
  o.out_dir = f.out;
  o.topic_suffix = f.topic_suffix;
  o.ros2_objects = f.ros2_objects;
  o.netns_prefix = f.netns_prefix;
  if (!f.record_dir.empty()) {
    std::error_code ec;
    fs::create_directories(f.record_dir, ec);
    if (ec) return IoError("--record: cannot create " + f.record_dir + ": " + ec.message());
    o.record_dir = fs::absolute(f.record_dir).string();
  }
  std::string pki;
  runtime::SecurityFiles observer;
  if (!f.secure_pki.empty()) {
    V2V_ASSIGN_OR_RETURN(pki, EnsureFleetPki(f, o.sdvs, cb));
    V2V_ASSIGN_OR_RETURN(observer, runtime::FleetPkiIdentity(pki, "observer"));
  }
  // The run's own spec first: `v2v fleet --spec OUT/fleet.json` repeats it.
  {
    std::error_code ec;
    fs::create_directories(f.out, ec);
    if (ec) return IoError("cannot create " + f.out + ": " + ec.message());
    V2V_RETURN_IF_ERROR(WriteFileAtomically((fs::path(f.out) / "fleet.json").string(), FleetSpecToJson(f) + "\n"));
  }
  // Each node runs `v2v node --spec` on the spec written for it (absolute: nodes may run in
  // network namespaces, the working directory is theirs too).
  const fs::path spec_dir = fs::absolute(fs::path(f.out) / "nodes");
  std::error_code ec;
  fs::remove_all(spec_dir, ec);  // an earlier run's specs must never start a node of this one
  fs::create_directories(spec_dir, ec);
  if (ec) return IoError("cannot create " + spec_dir.string() + ": " + ec.message());
  std::vector<std::string> spec_errors;
  o.node_command = [&f, pki, spec_dir, &spec_errors](const runtime::NodeLaunch& l) {
    const std::string path = (spec_dir / ("vehicle_" + std::to_string(l.id) + ".json")).string();
    const Status written = WriteFileAtomically(path, NodeSpecToJson(FleetNodeSpec(f, l, pki)) + "\n");
    if (!written.ok()) spec_errors.push_back(written.message());
    return std::vector<std::string>{f.node_binary, "node", "--spec", path};
  };
  if (cb.log) {
    char line[768];
    std::snprintf(line, sizeof line, "fleet: seed %llu, %zu SDVs, frames %d..%d, method %s, %s%s, link %s, time scale %.2f, startup %.1f s, host %s",
                  static_cast<unsigned long long>(f.seed), o.sdvs.size(), f.first_frame, f.first_frame + f.frames - 1, o.method.c_str(),
                  f.dds.c_str(), f.secure_pki.empty() ? "" : " (DDS Security)", f.link.link.c_str(), f.time_scale, o.startup_s,
                  ToString(DescribeHostCpu()).c_str());
    cb.log(line);
  }
  // The online scorer listens before any node starts publishing.
  std::unique_ptr<FleetScorer> scorer;
  if (f.score && !synthetic) {
    ScorerOptions so;
    so.vendor = f.dds == "fastdds" ? runtime::Vendor::kFastDds : runtime::Vendor::kCyclone;
    so.topic_suffix = f.topic_suffix;
    so.fleet = o.sdvs;
    so.transport.security = observer;
    V2V_ASSIGN_OR_RETURN(scorer, FleetScorer::Create(so));
  }
  V2V_ASSIGN_OR_RETURN(runtime::FleetReport report, runtime::RunFleet(o, interrupt, cb.progress));
  if (!spec_errors.empty()) return IoError("fleet: could not write a node spec: " + spec_errors.front());
  FleetOutcome outcome;
  outcome.all_ok = report.all_ok;
  outcome.table = report.table;
  if (scorer) {
    scorer->Stop();
    FleetResultsOptions ro;
    ro.out_dir = f.out;
    ro.verify = f.verify;
    ro.pipeline = f.pipeline.options;
    ro.grid = config.grid;
    V2V_ASSIGN_OR_RETURN(ro.pipeline.method, aggregation::ParseMethod(o.method));
    V2V_ASSIGN_OR_RETURN(FleetResults results, AddFleetResults(ro, scene, o.sdvs, f.first_frame, f.frames, *scorer, &report.json));
    outcome.table += results.table;
    outcome.verified = results.verified;
  }
  outcome.report_json = report.json;
  return outcome;
}

}  // namespace v2v::vehicle
