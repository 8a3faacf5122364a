// `v2v node` (one SDV process) and `v2v fleet` (the launcher).
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "cli/fleet_run.h"
#include "runtime/fleet/fleet_launcher.h"
#include "runtime/node/dds_sensor_source.h"
#include "runtime/node/vehicle_node.h"
#include "runtime/sim_clock.h"
#include "sim/labels.h"
#include "sim/scene.h"
#include "sim/sdv_selection.h"
#include "vehicle/sim_sensor_source.h"
#include "vehicle/sweep_recording.h"
#include "vehicle/vehicle_pipeline.h"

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

// A ROS 2 topic name as rcl accepts it: "/" then "/"-separated tokens of [A-Za-z0-9_], not
// starting with a digit, no empty token. Returns "" or the error (CLI11 validator).
std::string Ros2TopicName(const std::string& name) {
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
  LinkArgs link;
  std::string metrics;
  std::string topic_suffix;
  std::string writer_registry;
  std::string dds_config;
  std::string secure;  // fleet PKI directory (deploy/security/make_fleet_pki.sh)
  int domain = 0;
  std::string ros2_objects;
  double ros2_min_score = 0;
  // Where the node senses: sim (V2V-Sim), dds (a vehicle stack's ROS 2 topics), recording (DIR).
  std::string sensor = "sim";
  std::string recording;
  std::string record;  // write the sweeps the node senses as a recording here
  std::string mcap;    // record the run as MCAP here
  std::string cloud_topic = "/sensing/lidar/concatenated/pointcloud";
  std::string odometry_topic = "/localization/kinematic_state";
  std::string footprint = "4.8x2.0";
  double sensor_period_ms = 100;
};

// "LxW" in metres, each in (0, 100).
std::pair<double, double> ParseFootprint(const std::string& s) {
  double l = 0, w = 0;
  char x = 0, extra = 0;
  if (std::sscanf(s.c_str(), "%lf%c%lf%c", &l, &x, &w, &extra) != 3 || x != 'x' || !(l > 0 && w > 0 && l < 100 && w < 100))
    throw CommandError("--footprint wants LENGTHxWIDTH in metres (e.g. 4.8x2.0), got '" + s + "'");
  return {l, w};
}

// The node's sensor, by --sensor; sets the clock of `o` for it.
std::unique_ptr<runtime::SensorSource> MakeSensor(const NodeArgs& a, CLI::App* cmd, const sim::Scene* scene,
                                                  runtime::NodeOptions& o) {
  if (a.sensor == "dds") {
    for (const char* opt : {"--epoch-ns", "--time-scale", "--first-frame", "--recording"})
      if (cmd->count(opt) > 0) throw CommandError(std::string(opt) + " does not apply to --sensor dds (a live sensor runs on the wall clock)");
    runtime::DdsSensorOptions d;
    d.vendor = o.vendor;
    d.transport = o.transport;
    d.cloud_topic = a.cloud_topic;
    d.odometry_topic = a.odometry_topic;
    d.period_ns = static_cast<int64_t>(a.sensor_period_ms * 1e6);
    const auto [l, w] = ParseFootprint(a.footprint);
    d.footprint = RotatedBox{Eigen::Vector2d::Zero(), l, w, 0.0};
    o.epoch_unix_ns = 0, o.time_scale = 1.0;
    o.max_sweeps = cmd->count("--frames") > 0 ? a.frames : 0;
    auto s = runtime::DdsSensorSource::Create(d);
    Check(s.status());
    return std::move(*s);
  }
  if (a.sensor == "recording") {
    if (a.recording.empty()) throw CommandError("--sensor recording needs --recording DIR (`v2v sim record-sweeps` writes one)");
    auto r = vehicle::ReadSweepRecording(a.recording);
    Check(r.status());
    return vehicle::ReplaySource(std::move(*r));
  }
  auto s = vehicle::SimSensorSource::Create(*scene, static_cast<int>(a.id), a.first_frame, a.frames, a.pipeline.options.threads);
  Check(s.status());
  return std::move(*s);
}

void RunNode(const GlobalOptions& g, const NodeArgs& a, CLI::App* cmd) {
  std::optional<sim::Scene> scene;
  if (a.sensor == "sim") scene = sim::GenerateScene(a.pipeline.Config(g), a.seed);
  runtime::NodeOptions o;
  o.id = a.id;
  o.fleet = ParseIds(a.fleet);
  o.epoch_unix_ns = a.epoch_ns != 0 ? a.epoch_ns : runtime::SimClock::WallNowNs() + 1'000'000'000;
  o.time_scale = a.time_scale;
  auto vendor = runtime::ParseVendor(a.dds);
  Check(vendor.status());
  o.vendor = *vendor;
  o.transport.domain_id = a.domain;
  o.transport.config_file = a.dds_config;
  if (!a.secure.empty() && a.sensor == "dds") throw CommandError("--sensor dds and --secure: the fleet permissions grant the v2v topics only, not rt/ topics (docs/security.md)");
  if (!a.secure.empty() && !a.ros2_objects.empty()) throw CommandError("--ros2-objects and --secure: the fleet permissions grant the v2v topics only, not rt/ topics (docs/security.md)");
  if (!a.secure.empty()) {
    auto files = runtime::FleetPkiIdentity(a.secure, "vehicle_" + std::to_string(a.id));
    Check(files.status());
    o.transport.security = *files;
  }
  auto policy = runtime::ParseLinkPolicy(a.link.link);
  Check(policy.status());
  o.link.policy = *policy;
  o.link.rate_scale = a.link.rate_scale;
  if (a.link.rate_mbps > 0) o.link.rate_table = {{0.0, a.link.rate_mbps}};
  if (a.link.range_m > 0) {
    o.link.range_m = a.link.range_m;
    o.link.carrier_sense_range_m = std::max(o.link.carrier_sense_range_m, 2 * a.link.range_m);
  }
  if (a.link.fragment_loss >= 0) o.link.per_near = o.link.per_at_range = a.link.fragment_loss;
  if (a.link.jitter_ms >= 0) o.link.jitter_sigma_s = a.link.jitter_ms * 1e-3;
  o.window.window_ns = static_cast<int64_t>(a.link.window_ms * 1e6);
  std::unique_ptr<runtime::SensorSource> source = MakeSensor(a, cmd, scene ? &*scene : nullptr, o);
  if (a.sensor == "recording" && a.epoch_ns == 0)  // its first sweep starts 1 s from now (a live run's stamps are Unix times)
    o.epoch_unix_ns = runtime::SimClock::WallNowNs() + 1'000'000'000 -
                      static_cast<int64_t>(static_cast<double>(source->Schedule().front().start_ns) / o.time_scale);
  runtime::SensorSource* sensor = source.get();
  std::unique_ptr<vehicle::RecordingSensorSource> recorder;
  if (!a.record.empty()) {
    auto r = vehicle::RecordingSensorSource::Create(*source, a.record);
    Check(r.status());
    recorder = std::move(*r);
    sensor = recorder.get();
  }
  o.window.max_age_ns = std::max<int64_t>(o.window.max_age_ns, o.window.window_ns + sensor->SweepPeriodNs());
  o.link.seed = a.seed;
  o.metrics_path = a.metrics;
  o.topic_suffix = a.topic_suffix;
  o.writer_registry_dir = a.writer_registry;
  o.ros2_objects_topic = a.ros2_objects;
  o.mcap_path = a.mcap;
  if (!a.mcap.empty()) {  // what `v2v score --mcap` needs to rebuild the scenario and its ground truth
    nlohmann::json run{{"id", a.id}, {"seed", a.seed}, {"fleet", o.fleet}, {"first_frame", a.first_frame}, {"frames", a.frames},
                       {"method", a.pipeline.method}, {"sensor", a.sensor}, {"config", g.config_path},
                       {"sync_triggers", a.pipeline.sync_triggers}};
    o.mcap_run_json = run.dump();
  }
  if (!a.mcap.empty() && scene) {  // the simulator knows the truth: the recording draws it
    const sim::Scene* sc = &*scene;
    const int ego = static_cast<int>(a.id);
    const std::vector<int> sdvs(o.fleet.begin(), o.fleet.end());
    o.ground_truth = [sc, ego, sdvs](int frame) {
      std::vector<runtime::GroundTruthBox> boxes;
      for (const sim::ObjectLabel& l : sim::LabelFrame(*sc, frame, ego, sdvs).objects) boxes.push_back({l.box, l.height, l.is_sdv});
      return boxes;
    };
  }
  o.ros2_min_score = a.ros2_min_score;
  std::unique_ptr<runtime::SweepProcessor> processor;
  if (a.pipeline.method == "synthetic") {
    auto synthetic = std::make_unique<runtime::SyntheticProcessor>(a.payload_bytes);
    synthetic->set_sender(a.id);
    processor = std::move(synthetic);
  } else {
    vehicle::PipelineOptions po = a.pipeline.options;
    auto method = aggregation::ParseMethod(a.pipeline.method);
    Check(method.status());
    po.method = *method;
    po.send_seed = a.seed;
    auto pipeline = vehicle::VehiclePipeline::Create(po, *sensor, LoadGridOrThrow(g), static_cast<int>(a.id));
    Check(pipeline.status());
    processor = std::move(*pipeline);
  }
  auto node = runtime::VehicleNode::Create(o, *sensor, std::move(processor));
  Check(node.status());
  g_node.store(node->get());
  InstallHandler(OnNodeSignal);
  auto summary = (*node)->Run();
  g_node.store(nullptr);
  Check(summary.status());
  std::printf("%s\n", runtime::NodeSummaryToJson(*summary).c_str());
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
    cmd->add_option("--frames", a->frames, "number of sweeps (--sensor dds: end after this many; default: at SIGTERM)")
        ->capture_default_str()->check(CLI::PositiveNumber);
    cmd->add_option("--epoch-ns", a->epoch_ns, "unix ns of sim time 0 (default: now + 1 s)");
    cmd->add_option("--time-scale", a->time_scale, "sim seconds per wall second")->capture_default_str()->check(CLI::Range(0.01, 100.0));
    cmd->add_option("--dds", a->dds, "cyclone or fastdds")->capture_default_str()->check(CLI::IsMember({"cyclone", "fastdds"}));
    cmd->add_option("--payload-bytes", a->payload_bytes, "frame size of --method synthetic")->capture_default_str()->check(CLI::Range(1, 4 << 20));
    a->link.Add(cmd);
    cmd->add_option("--metrics", a->metrics, "JSON-lines metrics file");
    cmd->add_option("--topic-suffix", a->topic_suffix, "appended to topic names (isolates runs)");
    cmd->add_option("--writer-registry", a->writer_registry, "a directory the fleet's nodes share: name this node's DDS writers there "
                    "and accept each --fleet id only from the writers its file names (`v2v fleet` passes OUT/writers; "
                    "default: ids bind to the first writer accepted)");
    cmd->add_option("--dds-config", a->dds_config, "vendor XML (default: the built-in loopback config, deploy/dds/)")->check(CLI::ExistingFile);
    cmd->add_option("--domain", a->domain, "DDS domain id")->capture_default_str()->check(CLI::Range(0, 230));
    cmd->add_option("--ros2-objects", a->ros2_objects, "also publish the fused objects as Autoware PredictedObjects on this ROS 2 "
                                                        "topic (e.g. /perception/object_recognition/objects; DDS topic rt/...); docs/integration.md")
        ->check(Ros2TopicName);
    cmd->add_option("--ros2-min-score", a->ros2_min_score, "leave boxes scored below this out of --ros2-objects (0: every box, "
                                                            "as on v2v_detections)")->capture_default_str()->check(CLI::Range(0.0, 1.0));
    cmd->add_option("--secure", a->secure, "DDS Security with identity vehicle_<id> from this fleet PKI directory "
                                           "(deploy/security/make_fleet_pki.sh); docs/security.md")->check(CLI::ExistingDirectory);
    cmd->add_option("--sensor", a->sensor, "where the vehicle senses: sim (V2V-Sim), dds (ROS 2 PointCloud2 + Odometry of a "
                                           "vehicle stack; wall clock) or recording (--recording)")
        ->capture_default_str()->check(CLI::IsMember({"sim", "dds", "recording"}));
    cmd->add_option("--recording", a->recording, "sweep recording to replay (`v2v sim record-sweeps`, `--record`); its first "
                                                 "sweep starts 1 s from now unless --epoch-ns")->check(CLI::ExistingDirectory);
    cmd->add_option("--mcap", a->mcap, "record the run as an MCAP file Foxglove opens (per sweep: status, fused objects, "
                                       "transform; docs/recording.md)");
    cmd->add_option("--record-sweeps", a->record, "also write the sweeps the node senses (any --sensor) as a sweep recording into this "
                                           "new directory, for `--sensor recording` (~2 MB per sweep)");
    cmd->add_option("--cloud-topic", a->cloud_topic, "--sensor dds: the LiDAR's sensor_msgs/PointCloud2 ROS 2 topic")
        ->capture_default_str()->check(Ros2TopicName);
    cmd->add_option("--odometry-topic", a->odometry_topic, "--sensor dds: the localiser's nav_msgs/Odometry ROS 2 topic")
        ->capture_default_str()->check(Ros2TopicName);
    cmd->add_option("--footprint", a->footprint, "--sensor dds: the vehicle's own box, LENGTHxWIDTH metres (its fusion ignores it)")
        ->capture_default_str();
    cmd->add_option("--sensor-period-ms", a->sensor_period_ms, "--sensor dds: the LiDAR's sweep period")
        ->capture_default_str()->check(CLI::Range(10.0, 1000.0));
    cmd->callback([&g, a, cmd] { RunNode(g, *a, cmd); });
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
    a->link.Add(cmd);
    cmd->add_option("--out", a->out, "output directory (metrics, logs, report.json)")->capture_default_str();
    cmd->add_option("--stall", a->stalls, "fault injection: SIGSTOP SDV INDEX at AT seconds, SIGCONT after FOR seconds (INDEX:AT:FOR, repeatable)");
    cmd->add_option("--skew", a->skews, "fault injection: SDV INDEX's clock runs MS sim milliseconds ahead (> 0) or behind (INDEX:MS, repeatable)");
    cmd->add_option("--kill", a->kills, "fault injection: SIGKILL SDV INDEX after SECONDS (INDEX:SECONDS, repeatable)");
    cmd->add_option("--topic-suffix", a->topic_suffix, "appended to topic names (isolates concurrent fleets)");
    cmd->add_option("--record", a->record_dir, "each vehicle records its run as DIR/vehicle_<id>.mcap (status, fused "
                                               "objects, transforms; Foxglove opens it: docs/recording.md)");
    cmd->add_flag("--ros2-objects", a->ros2_objects, "each vehicle also publishes Autoware PredictedObjects on "
                                                     "/v2v<suffix>/vehicle_<id>/perception/object_recognition/objects (docs/integration.md)");
    cmd->add_option("--netns-prefix", a->netns_prefix, "run node i in network namespace PREFIXi (see deploy/netns/fleet_netns.sh)");
    cmd->add_option("--dds-config", a->dds_config, "vendor XML for every node (with --netns-prefix: the generated one)")->check(CLI::ExistingFile);
    cmd->add_option("--secure", a->secure_pki, "DDS Security (authenticated, access-controlled, encrypted) with the fleet PKI "
                                               "in this directory; made with deploy/security/make_fleet_pki.sh if missing; docs/security.md");
    cmd->callback([&g, a] {
      InstallHandler(OnFleetSignal);
      const FleetOutcome r = RunFleetOnce(g, *a, &g_interrupt);
      if (!r.all_ok) throw CommandError("some vehicles did not finish cleanly (see the table)");
      if (!r.verified) throw CommandError("the fleet's output differs from the offline reference (see the report)");
    });
  }
}

}  // namespace v2v::cli
