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

struct NodeArgs {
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
  const sim::SimConfig config = LoadSimConfigOrThrow(g);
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
  auto node = runtime::VehicleNode::Create(o, scene, std::make_unique<runtime::SyntheticPayloadSource>(a.payload_bytes));
  Check(node.status());
  g_node.store(node->get());
  InstallHandler(OnNodeSignal);
  auto summary = (*node)->Run();
  g_node.store(nullptr);
  Check(summary.status());
  std::printf("%s\n", runtime::NodeSummaryToJson(*summary).c_str());
}

struct FleetArgs {
  uint64_t seed = 300000;
  int sdvs = 5;
  int first_frame = 0;
  int frames = 50;
  double time_scale = 1.0;
  double startup_s = 3.0;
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
  const sim::SimConfig config = LoadSimConfigOrThrow(g);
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
  o.startup_s = a.startup_s;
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
  std::printf("fleet: seed %llu, %zu SDVs, frames %d..%d, %s, link %s, %zu-byte frames, time scale %.2f\n",
              static_cast<unsigned long long>(a.seed), o.sdvs.size(), a.first_frame, a.first_frame + a.frames - 1,
              a.dds.c_str(), a.link.c_str(), a.payload_bytes, a.time_scale);
  std::fflush(stdout);
  InstallHandler(OnFleetSignal);
  auto report = runtime::RunFleet(o, &g_interrupt);
  Check(report.status());
  std::cout << report->table << "report: " << a.out << "/report.json\n";
  if (!report->all_ok) throw CommandError("some vehicles did not finish cleanly (see the table)");
}

}  // namespace

void AddRuntimeCommands(CLI::App& app, const GlobalOptions& g) {
  {
    auto* cmd = app.add_subcommand("node", "run one SDV: publish its frames, receive, model the link, fuse");
    auto a = std::make_shared<NodeArgs>();
    cmd->add_option("--seed", a->seed, "scenario (V2V-Sim snippet seed)")->capture_default_str();
    cmd->add_option("--id", a->id, "this vehicle's actor id")->required();
    cmd->add_option("--fleet", a->fleet, "comma-separated ids of all SDVs (known senders)");
    cmd->add_option("--first-frame", a->first_frame, "first frame")->capture_default_str()->check(CLI::NonNegativeNumber);
    cmd->add_option("--frames", a->frames, "number of sweeps")->capture_default_str()->check(CLI::PositiveNumber);
    cmd->add_option("--epoch-ns", a->epoch_ns, "unix ns of sim time 0 (default: now + 1 s)");
    cmd->add_option("--time-scale", a->time_scale, "sim seconds per wall second")->capture_default_str()->check(CLI::Range(0.01, 100.0));
    cmd->add_option("--dds", a->dds, "cyclone or fastdds")->capture_default_str()->check(CLI::IsMember({"cyclone", "fastdds"}));
    cmd->add_option("--payload-bytes", a->payload_bytes, "synthetic frame size")->capture_default_str()->check(CLI::Range(1, 4 << 20));
    cmd->add_option("--link", a->link, "ideal, radio or trace")->capture_default_str();
    cmd->add_option("--rate-scale", a->rate_scale, "multiplies the radio rate table")->capture_default_str()->check(CLI::PositiveNumber);
    cmd->add_option("--rate-mbps", a->rate_mbps, "flat radio rate instead of the distance table")->check(CLI::PositiveNumber);
    cmd->add_option("--metrics", a->metrics, "JSON-lines metrics file");
    cmd->add_option("--topic-suffix", a->topic_suffix, "appended to topic names (isolates runs)");
    cmd->add_option("--domain", a->domain, "DDS domain id")->capture_default_str()->check(CLI::Range(0, 230));
    cmd->callback([&g, a] { RunNode(g, *a); });
  }
  {
    auto* cmd = app.add_subcommand("fleet", "run N SDV processes on one host and report");
    auto a = std::make_shared<FleetArgs>();
    cmd->add_option("--seed", a->seed, "scenario (V2V-Sim snippet seed)")->capture_default_str();
    cmd->add_option("--sdvs", a->sdvs, "number of SDVs (recording vehicle + nearest candidates)")->capture_default_str()->check(CLI::Range(1, 64));
    cmd->add_option("--first-frame", a->first_frame, "first frame")->capture_default_str()->check(CLI::NonNegativeNumber);
    cmd->add_option("--frames", a->frames, "number of sweeps")->capture_default_str()->check(CLI::PositiveNumber);
    cmd->add_option("--time-scale", a->time_scale, "sim seconds per wall second")->capture_default_str()->check(CLI::Range(0.01, 100.0));
    cmd->add_option("--startup", a->startup_s, "wall seconds for processes to start and discover")->capture_default_str()->check(CLI::Range(0.5, 60.0));
    cmd->add_option("--dds", a->dds, "cyclone, fastdds or mixed")->capture_default_str()->check(CLI::IsMember({"cyclone", "fastdds", "mixed"}));
    cmd->add_option("--payload-bytes", a->payload_bytes, "synthetic frame size")->capture_default_str()->check(CLI::Range(1, 4 << 20));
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
