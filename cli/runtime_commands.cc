// `v2v node` (one SDV process) and `v2v fleet` (the launcher).
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>

#include "cli/commands.h"
#include "runtime/fleet/fleet_launcher.h"
#include "runtime/node/vehicle_node.h"
#include "runtime/sim_clock.h"
#include "sim/scene.h"
#include "sim/sdv_selection.h"
#include "vehicle/vehicle_pipeline.h"
#include "cli/fleet_results.h"

namespace v2v::cli {
namespace {

std::atomic<runtime::VehicleNode*> g_node{nullptr};
std::atomic<bool> g_interrupt{false};

extern "C" void OnNodeSignal(int) {
  if (runtime::VehicleNode* n = g_node.load()) n->Stop();  // an atomic store: signal-safe
}
extern "C" void OnFleetSignal(int) { g_interrupt.store(true); }

void InstallHandler(void (*fn)(int)) {
  struct sigaction sa {};
  sa.sa_handler = fn;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

std::vector<uint32_t> ParseIds(const std::string& s) {
  std::vector<uint32_t> ids;
  std::stringstream ss(s);
  std::string tok;
  while (std::getline(ss, tok, ',')) {
    if (tok.empty()) continue;
    try {
      ids.push_back(static_cast<uint32_t>(std::stoul(tok)));
    } catch (...) {
      throw CommandError("bad vehicle id '" + tok + "' in --fleet");
    }
  }
  return ids;
}

// What a node runs per sweep (shared by `v2v node` and `v2v fleet`, which passes them on).
struct PipelineArgs {
  std::string method = "v2vnet+codec";
  vehicle::PipelineOptions options;
  bool sync_triggers = false;

  void Add(CLI::App* cmd) {
    cmd->add_option("--method", method, "what the vehicles send and fuse: nofusion, output, lidar, v2vnet, v2vnet+codec, mixed, "
                                        "or synthetic (fixed-size random frames, no perception; transport tests)")
        ->capture_default_str()
        ->check(CLI::IsMember({"synthetic", "nofusion", "output", "lidar", "v2vnet", "v2vnet+codec", "mixed"}));
    cmd->add_option("--backbone", options.backbone_weights, "single-vehicle network (backbone + output network)")->capture_default_str();
    cmd->add_option("--fusion-weights", options.fusion_weights, "V2VNet aggregation + output network")->capture_default_str();
    cmd->add_option("--codec-weights", options.codec_weights, "learned feature codec")->capture_default_str();
    cmd->add_option("--draco-bits", options.draco_bits, "LiDAR Fusion: Draco position bits")->capture_default_str()->check(CLI::Range(1, 30));
    cmd->add_flag("--sync-triggers", sync_triggers, "every SDV sweeps at the frame time (sim.sdv.max_trigger_offset_s = 0), as `v2v eval` assumes");
  }
  // The node arguments that reproduce these options.
  std::vector<std::string> NodeArgs() const {
    std::vector<std::string> a = {"--backbone", options.backbone_weights, "--fusion-weights", options.fusion_weights,
                                  "--codec-weights", options.codec_weights, "--draco-bits", std::to_string(options.draco_bits)};
    if (sync_triggers) a.push_back("--sync-triggers");
    return a;
  }
  sim::SimConfig Config(const GlobalOptions& g) const {
    sim::SimConfig c = LoadSimConfigOrThrow(g);
    if (sync_triggers) c.sdv.max_trigger_offset_s = 0;
    return c;
  }
};

struct NodeArgs {
  PipelineArgs pipeline;
  uint64_t seed = 300000;
  uint32_t id = 0;
  std::string fleet;
  int first_frame = 0;
  int frames = 50;
  int64_t epoch_ns = 0;
  double time_scale = 1.0;
  std::string dds = "cyclone";
  size_t payload_bytes = 30'000;
  std::string link = "radio";
  double rate_scale = 1.0;
  double rate_mbps = 0.0;
  std::string metrics;
  std::string topic_suffix;
  int domain = 0;
};

void RunNode(const GlobalOptions& g, const NodeArgs& a) {
  const sim::SimConfig config = a.pipeline.Config(g);
  const sim::Scene scene = sim::GenerateScene(config, a.seed);
  runtime::NodeOptions o;
  o.id = a.id;
  o.fleet = ParseIds(a.fleet);
  o.first_frame = a.first_frame;
  o.num_frames = a.frames;
  o.epoch_unix_ns = a.epoch_ns != 0 ? a.epoch_ns : runtime::SimClock::WallNowNs() + 1'000'000'000;
  o.time_scale = a.time_scale;
  auto vendor = runtime::ParseVendor(a.dds);
  Check(vendor.status());
  o.vendor = *vendor;
  o.transport.domain_id = a.domain;
  auto policy = runtime::ParseLinkPolicy(a.link);
  Check(policy.status());
  o.link.policy = *policy;
  o.link.rate_scale = a.rate_scale;
  if (a.rate_mbps > 0) o.link.rate_table = {{0.0, a.rate_mbps}};
  o.link.seed = a.seed;
  o.metrics_path = a.metrics;
  o.topic_suffix = a.topic_suffix;
  std::unique_ptr<runtime::SweepProcessor> processor;
  if (a.pipeline.method == "synthetic") {
    auto synthetic = std::make_unique<runtime::SyntheticProcessor>(a.payload_bytes);
    synthetic->set_sender(a.id);
    processor = std::move(synthetic);
  } else {
    vehicle::PipelineOptions po = a.pipeline.options;
    auto method = vehicle::ParseFleetMethod(a.pipeline.method);
    Check(method.status());
    po.method = *method;
    auto pipeline = vehicle::VehiclePipeline::Create(po, scene, perception::BevGrid(), static_cast<int>(a.id));
    Check(pipeline.status());
    processor = std::move(*pipeline);
  }
  auto node = runtime::VehicleNode::Create(o, scene, std::move(processor));
  Check(node.status());
  g_node.store(node->get());
  InstallHandler(OnNodeSignal);
  auto summary = (*node)->Run();
  g_node.store(nullptr);
  Check(summary.status());
  std::printf("%s\n", runtime::NodeSummaryToJson(*summary).c_str());
}

struct FleetArgs {
  PipelineArgs pipeline;
  bool verify = false;
  bool score = true;
  uint64_t seed = 300000;
  int sdvs = 5;
  int first_frame = 0;
  int frames = 50;
  double time_scale = 1.0;
  double startup_s = 0.0;
  std::string dds = "cyclone";
  size_t payload_bytes = 30'000;
  std::string link = "radio";
  double rate_scale = 1.0;
  double rate_mbps = 0.0;
  std::string out = "out/fleet";
  std::vector<std::string> kills;
  std::string topic_suffix;
};

void RunFleetCommand(const GlobalOptions& g, const FleetArgs& a) {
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
  o.v2v_binary = self;
  o.config_path = g.config_path;
  o.seed = a.seed;
  o.first_frame = a.first_frame;
  o.num_frames = a.frames;
  o.time_scale = a.time_scale;
  // Real pipelines load three networks and a ray caster per process before the epoch.
  o.startup_s = a.startup_s > 0 ? a.startup_s
                                 : (a.pipeline.method == "synthetic" ? 3.0 : 5.0 + 1.5 * static_cast<double>(o.sdvs.size()));
  o.method = a.pipeline.method;
  if (o.method != "synthetic") o.node_args = a.pipeline.NodeArgs();
  else if (a.pipeline.sync_triggers) o.node_args = {"--sync-triggers"};
  o.dds = a.dds;
  o.payload_bytes = a.payload_bytes;
  o.link = a.link;
  o.rate_scale = a.rate_scale;
  o.rate_mbps = a.rate_mbps;
  o.out_dir = a.out;
  o.topic_suffix = a.topic_suffix;
  for (const std::string& k : a.kills) {
    const size_t colon = k.find(':');
    try {
      if (colon == std::string::npos) throw std::invalid_argument(k);
      o.kill_after.emplace_back(std::stoul(k.substr(0, colon)), std::stod(k.substr(colon + 1)));
    } catch (...) {
      throw CommandError("--kill expects INDEX:SECONDS, got '" + k + "'");
    }
  }
  std::printf("fleet: seed %llu, %zu SDVs, frames %d..%d, method %s, %s, link %s, time scale %.2f, startup %.1f s\n",
              static_cast<unsigned long long>(a.seed), o.sdvs.size(), a.first_frame, a.first_frame + a.frames - 1,
              o.method.c_str(), a.dds.c_str(), a.link.c_str(), a.time_scale, o.startup_s);
  std::fflush(stdout);
  // The online scorer listens before any node starts publishing.
  std::unique_ptr<vehicle::FleetScorer> scorer;
  if (a.score && o.method != "synthetic") {
    vehicle::ScorerOptions so;
    so.vendor = a.dds == "fastdds" ? runtime::Vendor::kFastDds : runtime::Vendor::kCyclone;
    so.topic_suffix = a.topic_suffix;
    so.fleet = o.sdvs;
    auto s = vehicle::FleetScorer::Create(so);
    Check(s.status());
    scorer = std::move(*s);
  }
  InstallHandler(OnFleetSignal);
  auto report = runtime::RunFleet(o, &g_interrupt);
  Check(report.status());
  std::cout << report->table;
  bool verified = true;
  if (scorer) {
    scorer->Stop();
    FleetResultsOptions ro;
    ro.out_dir = a.out;
    ro.verify = a.verify;
    ro.pipeline = a.pipeline.options;
    auto m = vehicle::ParseFleetMethod(o.method);
    Check(m.status());
    ro.pipeline.method = *m;
    auto results = AddFleetResults(ro, scene, o.sdvs, a.first_frame, a.frames, *scorer, &report->json);
    Check(results.status());
    std::cout << results->table;
    verified = results->verified;
  }
  std::cout << "report: " << a.out << "/report.json\n";
  if (!report->all_ok) throw CommandError("some vehicles did not finish cleanly (see the table)");
  if (!verified) throw CommandError("the fleet's output differs from the offline reference (see the report)");
}

}  // namespace

void AddRuntimeCommands(CLI::App& app, const GlobalOptions& g) {
  {
    auto* cmd = app.add_subcommand("node", "run one SDV: sense, perceive, publish, receive, model the link, fuse, publish detections");
    auto a = std::make_shared<NodeArgs>();
    a->pipeline.Add(cmd);
    cmd->add_option("--seed", a->seed, "scenario (V2V-Sim snippet seed)")->capture_default_str();
    cmd->add_option("--id", a->id, "this vehicle's actor id")->required();
    cmd->add_option("--fleet", a->fleet, "comma-separated ids of all SDVs (known senders)");
    cmd->add_option("--first-frame", a->first_frame, "first frame")->capture_default_str()->check(CLI::NonNegativeNumber);
    cmd->add_option("--frames", a->frames, "number of sweeps")->capture_default_str()->check(CLI::PositiveNumber);
    cmd->add_option("--epoch-ns", a->epoch_ns, "unix ns of sim time 0 (default: now + 1 s)");
    cmd->add_option("--time-scale", a->time_scale, "sim seconds per wall second")->capture_default_str()->check(CLI::Range(0.01, 100.0));
    cmd->add_option("--dds", a->dds, "cyclone or fastdds")->capture_default_str()->check(CLI::IsMember({"cyclone", "fastdds"}));
    cmd->add_option("--payload-bytes", a->payload_bytes, "frame size of --method synthetic")->capture_default_str()->check(CLI::Range(1, 4 << 20));
    cmd->add_option("--link", a->link, "ideal, radio or trace")->capture_default_str();
    cmd->add_option("--rate-scale", a->rate_scale, "multiplies the radio rate table")->capture_default_str()->check(CLI::PositiveNumber);
    cmd->add_option("--rate-mbps", a->rate_mbps, "flat radio rate instead of the distance table")->check(CLI::PositiveNumber);
    cmd->add_option("--metrics", a->metrics, "JSON-lines metrics file");
    cmd->add_option("--topic-suffix", a->topic_suffix, "appended to topic names (isolates runs)");
    cmd->add_option("--domain", a->domain, "DDS domain id")->capture_default_str()->check(CLI::Range(0, 230));
    cmd->callback([&g, a] { RunNode(g, *a); });
  }
  {
    auto* cmd = app.add_subcommand("fleet", "run N SDV processes on one host, score them online, and report");
    auto a = std::make_shared<FleetArgs>();
    a->pipeline.Add(cmd);
    cmd->add_flag("--verify", a->verify, "after the run, recompute every vehicle's frames offline and require identical "
                                         "bitstreams and detections (needs --link ideal --sync-triggers; nofusion, v2vnet, v2vnet+codec)");
    cmd->add_flag("!--no-score", a->score, "do not score the detections online");
    cmd->add_option("--seed", a->seed, "scenario (V2V-Sim snippet seed)")->capture_default_str();
    cmd->add_option("--sdvs", a->sdvs, "number of SDVs (recording vehicle + nearest candidates)")->capture_default_str()->check(CLI::Range(1, 64));
    cmd->add_option("--first-frame", a->first_frame, "first frame")->capture_default_str()->check(CLI::NonNegativeNumber);
    cmd->add_option("--frames", a->frames, "number of sweeps")->capture_default_str()->check(CLI::PositiveNumber);
    cmd->add_option("--time-scale", a->time_scale, "sim seconds per wall second")->capture_default_str()->check(CLI::Range(0.01, 100.0));
    cmd->add_option("--startup", a->startup_s, "wall seconds for processes to load and discover (default: 3 for synthetic, 5 + 1.5 per SDV otherwise)")->check(CLI::Range(0.5, 120.0));
    cmd->add_option("--dds", a->dds, "cyclone, fastdds or mixed")->capture_default_str()->check(CLI::IsMember({"cyclone", "fastdds", "mixed"}));
    cmd->add_option("--payload-bytes", a->payload_bytes, "frame size of --method synthetic")->capture_default_str()->check(CLI::Range(1, 4 << 20));
    cmd->add_option("--link", a->link, "ideal or radio")->capture_default_str()->check(CLI::IsMember({"ideal", "radio"}));
    cmd->add_option("--rate-scale", a->rate_scale, "multiplies the radio rate table")->capture_default_str()->check(CLI::PositiveNumber);
    cmd->add_option("--rate-mbps", a->rate_mbps, "flat radio rate instead of the distance table")->check(CLI::PositiveNumber);
    cmd->add_option("--out", a->out, "output directory (metrics, logs, report.json)")->capture_default_str();
    cmd->add_option("--kill", a->kills, "fault injection: SIGKILL SDV INDEX after SECONDS (INDEX:SECONDS, repeatable)");
    cmd->add_option("--topic-suffix", a->topic_suffix, "appended to topic names (isolates concurrent fleets)");
    cmd->callback([&g, a] { RunFleetCommand(g, *a); });
  }
}

}  // namespace v2v::cli
