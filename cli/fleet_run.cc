#include "cli/fleet_run.h"

#include <unistd.h>

#include <algorithm>
#include <climits>
#include <filesystem>
#include <cstdlib>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>

#include "cli/fleet_results.h"
#include "runtime/fleet/fleet_launcher.h"
#include "runtime/transport/security.h"
#include "sim/scene.h"
#include "sim/sdv_selection.h"
#include "vehicle/fleet_scorer.h"

namespace v2v::cli {
namespace {

std::string Num(double v) {
  char b[32];
  std::snprintf(b, sizeof(b), "%.9g", v);
  return b;
}

// The fleet PKI in `dir` with an identity for every SDV, made (or extended: the script keeps
// an existing CA) with deploy/security/make_fleet_pki.sh where one is missing. Returns the
// absolute directory, since nodes may run elsewhere (network namespaces).
std::string EnsureFleetPki(const std::string& dir, const std::vector<uint32_t>& sdvs) {
  auto complete = [&] {
    if (!runtime::FleetPkiIdentity(dir, "observer").ok()) return false;
    for (uint32_t id : sdvs)
      if (!runtime::FleetPkiIdentity(dir, "vehicle_" + std::to_string(id)).ok()) return false;
    return true;
  };
  if (!complete()) {
    const std::string script = std::string(V2V_SOURCE_DIR) + "/deploy/security/make_fleet_pki.sh";
    if (::access(script.c_str(), X_OK) != 0)
      throw CommandError("--secure: " + dir + " lacks identities and " + script + " is not available to make them");
    std::string ids;
    for (uint32_t id : sdvs) ids += (ids.empty() ? "" : ",") + std::to_string(id);
    std::printf("fleet: making the fleet PKI in %s (vehicles %s, observer)\n", dir.c_str(), ids.c_str());
    std::fflush(stdout);
    const std::string cmd = "bash '" + script + "' '" + dir + "' " + ids + " >/dev/null";
    if (std::system(cmd.c_str()) != 0 || !complete()) throw CommandError("--secure: could not make the fleet PKI (" + cmd + ")");
  }
  char resolved[PATH_MAX];
  if (::realpath(dir.c_str(), resolved) == nullptr) throw CommandError("--secure: cannot resolve " + dir);
  return resolved;
}

}  // namespace

void PipelineArgs::Add(CLI::App* cmd) {
    cmd->add_option("--method", method, "what the vehicles send and fuse: nofusion, output, lidar, v2vnet (raw z), v2vnet+codec (learned codec), "
                                        "v2vnet+quant8 (8-bit + zstd), mixed, "
                                        "or synthetic (fixed-size random frames, no perception; transport tests)")
        ->capture_default_str()
        ->check(CLI::IsMember({"synthetic", "nofusion", "output", "lidar", "v2vnet", "v2vnet+codec", "v2vnet+quant8", "mixed"}));
    cmd->add_option("--backbone", options.backbone_weights, "single-vehicle network (backbone + output network)")->capture_default_str();
    cmd->add_option("--fusion-weights", options.fusion_weights, "V2VNet aggregation + output network")->capture_default_str();
    cmd->add_option("--codec-weights", options.codec_weights, "learned feature codec")->capture_default_str();
    cmd->add_option("--lidar-weights", options.lidar_weights, "LiDAR Fusion's detector (`v2v train --stage lidar`; empty: the single-vehicle network)")
        ->capture_default_str();
    cmd->add_option("--draco-bits", options.draco_bits, "LiDAR Fusion: Draco position bits")->capture_default_str()->check(CLI::Range(1, 30));
    cmd->add_option("--output-min-score", options.output_min_score, "Output Fusion: the lowest score a vehicle sends")
        ->capture_default_str()->check(CLI::Range(0.0, 0.99));
    cmd->add_option("--output-nms-iou", options.output_nms_iou, "Output Fusion: the receiver's NMS IoU over its own and the received boxes")
        ->capture_default_str()->check(CLI::Range(0.01, 0.99));
    cmd->add_flag("--sync-triggers", sync_triggers, "every SDV sweeps at the frame time (sim.sdv.max_trigger_offset_s = 0), as `v2v eval` assumes");
  }

std::vector<std::string> PipelineArgs::NodeArgs() const {
    std::vector<std::string> a = {"--backbone", options.backbone_weights, "--fusion-weights", options.fusion_weights,
                                  "--codec-weights", options.codec_weights, "--draco-bits", std::to_string(options.draco_bits)};
    if (!options.lidar_weights.empty()) a.insert(a.end(), {"--lidar-weights", options.lidar_weights});
    char score[32];
    std::snprintf(score, sizeof score, "%.17g", options.output_min_score);
    a.insert(a.end(), {"--output-min-score", score});
    std::snprintf(score, sizeof score, "%.17g", options.output_nms_iou);
    a.insert(a.end(), {"--output-nms-iou", score});
    if (sync_triggers) a.push_back("--sync-triggers");
    return a;
  }

sim::SimConfig PipelineArgs::Config(const GlobalOptions& g) const {
    sim::SimConfig c = LoadSimConfigOrThrow(g);
    if (sync_triggers) c.sdv.max_trigger_offset_s = 0;
    return c;
}

void LinkArgs::Add(CLI::App* cmd) {
  cmd->add_option("--link", link, "ideal, radio or trace")->capture_default_str();
  cmd->add_option("--rate-scale", rate_scale, "multiplies the radio rate table")->capture_default_str()->check(CLI::PositiveNumber);
  cmd->add_option("--rate-mbps", rate_mbps, "flat radio rate instead of the distance table")->check(CLI::PositiveNumber);
  cmd->add_option("--range", range_m, "broadcast range, m (default 70)")->check(CLI::Range(1.0, 2000.0));
  cmd->add_option("--fragment-loss", fragment_loss, "flat loss rate per 1400-byte fragment, 0..1 (default: by distance)")
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--jitter-ms", jitter_ms, "access-latency jitter sigma, ms (default 0.5)")->check(CLI::Range(0.0, 1000.0));
  cmd->add_option("--window-ms", window_ms, "fusion deadline after the receiver's sweep start, ms")
      ->capture_default_str()
      ->check(CLI::Range(100.0, 1000.0));
}

std::vector<std::string> LinkArgs::NodeArgs() const {
  std::vector<std::string> a = {"--window-ms", Num(window_ms)};
  if (range_m > 0) a.insert(a.end(), {"--range", Num(range_m)});
  if (fragment_loss >= 0) a.insert(a.end(), {"--fragment-loss", Num(fragment_loss)});
  if (jitter_ms >= 0) a.insert(a.end(), {"--jitter-ms", Num(jitter_ms)});
  return a;
}

FleetOutcome RunFleetOnce(const GlobalOptions& g, const FleetArgs& a, const std::atomic<bool>* interrupt) {
  const sim::SimConfig config = a.pipeline.Config(g);
  if (a.first_frame + a.frames > config.NumFrames())
    throw CommandError("--first-frame + --frames must be at most " + std::to_string(config.NumFrames()));
  const sim::Scene scene = sim::GenerateScene(config, a.seed);
  // The recording vehicle and its nearest candidates at the first frame.
  std::vector<int> cands = sim::CandidatesAt(scene, a.first_frame);
  const Eigen::Vector2d ego =
      scene.actors[static_cast<size_t>(scene.recording_actor)].track.PoseAt(scene.FrameTime(a.first_frame)).translation();
  std::sort(cands.begin(), cands.end(), [&](int x, int y) {
    return (scene.actors[static_cast<size_t>(x)].track.PoseAt(scene.FrameTime(a.first_frame)).translation() - ego).norm() <
           (scene.actors[static_cast<size_t>(y)].track.PoseAt(scene.FrameTime(a.first_frame)).translation() - ego).norm();
  });
  runtime::FleetOptions o;
  o.sdvs.push_back(static_cast<uint32_t>(scene.recording_actor));
  for (int c : cands)
    if (static_cast<int>(o.sdvs.size()) < a.sdvs) o.sdvs.push_back(static_cast<uint32_t>(c));
  if (static_cast<int>(o.sdvs.size()) < a.sdvs)
    std::fprintf(stderr, "v2v fleet: only %zu SDV candidates within 70 m at frame %d\n", o.sdvs.size(), a.first_frame);
  char self[4096];
  const ssize_t n = readlink("/proc/self/exe", self, sizeof(self) - 1);
  if (n <= 0) throw CommandError("cannot find the v2v binary (/proc/self/exe)");
  self[n] = '\0';
  o.seed = a.seed;
  o.first_frame = a.first_frame;
  o.num_frames = a.frames;
  o.sweep_period_ns = config.FramePeriodNs();
  o.time_scale = a.time_scale;
  // Real pipelines load three networks and a ray caster per process before the epoch.
  o.startup_s = a.startup_s > 0 ? a.startup_s
                                 : (a.pipeline.method == "synthetic" ? 3.0 : 5.0 + 1.5 * static_cast<double>(o.sdvs.size()));
  o.method = a.pipeline.method;
  // What every node gets beyond what the launcher settles per node (NodeLaunch).
  std::vector<std::string> node_args;
  if (o.method != "synthetic") node_args = a.pipeline.NodeArgs();
  else if (a.pipeline.sync_triggers) node_args = {"--sync-triggers"};
  o.dds = a.dds;
  o.payload_bytes = a.payload_bytes;
  o.link = a.link.link;
  {
    const std::vector<std::string> l = a.link.NodeArgs();
    node_args.insert(node_args.end(), l.begin(), l.end());
  }
  if (a.link.rate_mbps > 0) node_args.insert(node_args.end(), {"--rate-mbps", Num(a.link.rate_mbps)});
  o.out_dir = a.out;
  o.topic_suffix = a.topic_suffix;
  o.ros2_objects = a.ros2_objects;
  if (!a.record_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(a.record_dir, ec);
    if (ec) throw CommandError("--record: cannot create " + a.record_dir + ": " + ec.message());
    o.record_dir = std::filesystem::absolute(a.record_dir).string();
  }
  o.netns_prefix = a.netns_prefix;
  if (!a.dds_config.empty()) node_args.insert(node_args.end(), {"--dds-config", a.dds_config});
  runtime::SecurityFiles observer;
  if (!a.secure_pki.empty() && a.ros2_objects) throw CommandError("--ros2-objects and --secure: the fleet permissions grant the v2v topics only, not rt/ topics (docs/security.md)");
  if (!a.secure_pki.empty()) {
    if (a.dds == "mixed")
      throw CommandError("--secure needs one vendor: Cyclone DDS 0.10 and Fast DDS 2.9 do not complete each other's "
                         "secure handshake (docs/security.md)");
    const std::string pki = EnsureFleetPki(a.secure_pki, o.sdvs);
    node_args.insert(node_args.end(), {"--secure", pki});
    auto files = runtime::FleetPkiIdentity(pki, "observer");
    Check(files.status());
    observer = *files;
  }
  for (const std::string& k : a.kills) {
    const size_t colon = k.find(':');
    try {
      if (colon == std::string::npos) throw std::invalid_argument(k);
      o.kill_after.emplace_back(std::stoul(k.substr(0, colon)), std::stod(k.substr(colon + 1)));
    } catch (...) {
      throw CommandError("--kill expects INDEX:SECONDS, got '" + k + "'");
    }
  }
  for (const std::string& k : a.stalls) {
    runtime::FleetOptions::Stall st;
    char extra = 0;
    if (std::sscanf(k.c_str(), "%zu:%lf:%lf%c", &st.index, &st.at_s, &st.for_s, &extra) != 3 || st.at_s < 0 || st.for_s <= 0)
      throw CommandError("--stall expects INDEX:AT_SECONDS:FOR_SECONDS, got '" + k + "'");
    o.stalls.push_back(st);
  }
  for (const std::string& k : a.skews) {
    size_t index = 0;
    double ms = 0;
    char extra = 0;
    if (std::sscanf(k.c_str(), "%zu:%lf%c", &index, &ms, &extra) != 2 || std::abs(ms) > 10'000)
      throw CommandError("--skew expects INDEX:MILLISECONDS (|ms| <= 10000), got '" + k + "'");
    o.clock_skew_ms.emplace_back(index, ms);
  }
  // `v2v node` for one vehicle: the flags that reproduce this fleet's options, then the launch's own.
  o.node_command = [binary = std::string(self), config = g.config_path, a, node_args, method = o.method,
                    topic_suffix = o.topic_suffix](const runtime::NodeLaunch& l) {
    std::vector<std::string> argv = {binary};
    if (!config.empty()) argv.insert(argv.end(), {"--config", config});
    std::string fleet;
    for (uint32_t id : l.fleet) fleet += (fleet.empty() ? "" : ",") + std::to_string(id);
    argv.insert(argv.end(), {"node", "--seed", std::to_string(a.seed), "--id", std::to_string(l.id), "--fleet", fleet,
                             "--first-frame", std::to_string(a.first_frame), "--frames", std::to_string(a.frames), "--epoch-ns",
                             std::to_string(l.epoch_unix_ns), "--time-scale", Num(a.time_scale), "--dds", l.vendor, "--method",
                             method, "--payload-bytes", std::to_string(a.payload_bytes), "--link", a.link.link, "--rate-scale",
                             Num(a.link.rate_scale), "--metrics", l.metrics_path, "--writer-registry", l.writer_registry_dir});
    if (!topic_suffix.empty()) argv.insert(argv.end(), {"--topic-suffix", topic_suffix});
    if (!l.ros2_objects_topic.empty()) argv.insert(argv.end(), {"--ros2-objects", l.ros2_objects_topic});
    if (!l.mcap_path.empty()) argv.insert(argv.end(), {"--mcap", l.mcap_path});
    argv.insert(argv.end(), node_args.begin(), node_args.end());
    return argv;
  };
  std::printf("fleet: seed %llu, %zu SDVs, frames %d..%d, method %s, %s%s, link %s, time scale %.2f, startup %.1f s\n",
              static_cast<unsigned long long>(a.seed), o.sdvs.size(), a.first_frame, a.first_frame + a.frames - 1,
              o.method.c_str(), a.dds.c_str(), a.secure_pki.empty() ? "" : " (DDS Security)", a.link.link.c_str(),
              a.time_scale, o.startup_s);
  std::fflush(stdout);
  // The online scorer listens before any node starts publishing.
  std::unique_ptr<vehicle::FleetScorer> scorer;
  if (a.score && o.method != "synthetic") {
    vehicle::ScorerOptions so;
    so.vendor = a.dds == "fastdds" ? runtime::Vendor::kFastDds : runtime::Vendor::kCyclone;
    so.topic_suffix = a.topic_suffix;
    so.fleet = o.sdvs;
    so.transport.security = observer;
    auto s = vehicle::FleetScorer::Create(so);
    Check(s.status());
    scorer = std::move(*s);
  }
  // A live line while the nodes run: redrawn in place on a terminal, every 10 s otherwise.
  const bool tty = isatty(fileno(stderr));
  double next_log_s = 10;
  auto report = runtime::RunFleet(o, interrupt, [&](const runtime::FleetProgress& p) {
    if (tty) {
      std::fprintf(stderr, "\r\033[Kfleet: %s", runtime::ToString(p).c_str());
    } else if (p.elapsed_s >= next_log_s) {
      std::fprintf(stderr, "fleet: %s\n", runtime::ToString(p).c_str());
      next_log_s = p.elapsed_s + 10;
    }
    std::fflush(stderr);
  });
  if (tty) std::fprintf(stderr, "\n");
  Check(report.status());
  std::cout << report->table;
  FleetOutcome outcome;
  outcome.all_ok = report->all_ok;
  if (scorer) {
    scorer->Stop();
    FleetResultsOptions ro;
    ro.out_dir = a.out;
    ro.verify = a.verify;
    ro.pipeline = a.pipeline.options;
    ro.grid = LoadGridOrThrow(g);
    auto m = aggregation::ParseMethod(o.method);
    Check(m.status());
    ro.pipeline.method = *m;
    auto results = AddFleetResults(ro, scene, o.sdvs, a.first_frame, a.frames, *scorer, &report->json);
    Check(results.status());
    std::cout << results->table;
    outcome.verified = results->verified;
  }
  std::cout << "report: " << a.out << "/report.json\n";
  std::cout.flush();
  outcome.report = nlohmann::json::parse(report->json, nullptr, false);
  return outcome;
}


}  // namespace v2v::cli
