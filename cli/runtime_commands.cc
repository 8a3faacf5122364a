// `v2v node` (one SDV process) and `v2v fleet` (the launcher).
#include <cstdio>
#include <memory>
#include <tuple>

#include "cli/commands.h"
#include "cli/fleet_run.h"
#include "cli/setting_options.h"
#include "vehicle/node_run.h"

namespace v2v::cli {
namespace {

// The flags of `v2v node` that a spec file replaces.
struct NodeFlags {
  vehicle::NodeSpec spec;
  std::string footprint = "4.8x2.0";
  std::string spec_file;
};

vehicle::NodeSpec SpecOfFlags(const GlobalOptions& g, const NodeFlags& f, CLI::App* cmd) {
  if (!f.spec_file.empty()) {
    for (const CLI::Option* opt : cmd->get_options())
      if (opt->count() > 0 && !opt->check_lname("spec"))
        throw CommandError("--spec takes every setting from " + f.spec_file + "; drop " + opt->get_name());
    auto s = vehicle::ReadNodeSpec(f.spec_file);
    Check(s.status());
    if (!g.config_path.empty() && g.config_path != s->config)
      throw CommandError("--config " + g.config_path + " differs from the spec's config '" + s->config + "'");
    return *s;
  }
  vehicle::NodeSpec s = f.spec;
  s.config = g.config_path;
  auto footprint = vehicle::ParseFootprint(f.footprint);
  Check(footprint.status());
  std::tie(s.footprint_length_m, s.footprint_width_m) = *footprint;
  if (s.sensor == "dds") {
    for (const char* opt : {"--epoch-ns", "--time-scale", "--first-frame", "--recording"})
      if (cmd->count(opt) > 0) throw CommandError(std::string(opt) + " does not apply to --sensor dds (a live sensor runs on the wall clock)");
    if (cmd->count("--frames") == 0) s.frames = 0;  // until SIGTERM
  }
  if (s.sensor == "recording" && s.recording.empty()) throw CommandError("--sensor recording needs --recording DIR (`v2v sim record-sweeps` writes one)");
  return s;
}

void RunNode(const GlobalOptions& g, const NodeFlags& f, CLI::App* cmd) {
  const vehicle::NodeSpec spec = SpecOfFlags(g, f, cmd);
  // Until the node exists a signal ends the process (a hung setup stays killable); then it stops the node.
  auto summary = vehicle::RunVehicleNode(spec, [](runtime::VehicleNode* n) {
    SetNodeToStop(n);
    if (n != nullptr) StopOnSignals();
  });
  Check(summary.status());
  std::printf("%s\n", runtime::NodeSummaryToJson(*summary).c_str());
}

}  // namespace

void AddRuntimeCommands(CLI::App& app, const GlobalOptions& g) {
  {
    auto* cmd = app.add_subcommand("node", "run one SDV: sense, perceive, publish, receive, model the link, fuse, publish detections");
    auto flags = std::make_shared<NodeFlags>();
    vehicle::NodeSpec* a = &flags->spec;
    cmd->add_option("--spec", flags->spec_file, "run the node spec in this JSON file (docs/node_spec.md; what `v2v fleet` writes to "
                    "OUT/nodes/vehicle_<id>.json) instead of these flags")->check(CLI::ExistingFile);
    AddSettingOptions(cmd, vehicle::PipelineSettings(a->pipeline));
    AddSettingOptions(cmd, vehicle::TopLevelSettings(*a));
    AddSettingOptions(cmd, vehicle::LinkSettings(a->link));
    cmd->add_option("--footprint", flags->footprint, "--sensor dds: the vehicle's own box, LENGTHxWIDTH metres (its fusion ignores it)")
        ->capture_default_str();
    cmd->callback([&g, flags, cmd] {
      if (flags->spec_file.empty() && cmd->count("--id") == 0) throw CommandError("--id is required (or --spec FILE)");
      RunNode(g, *flags, cmd);
    });
  }
  {
    auto* cmd = app.add_subcommand("fleet", "run N SDV processes on one host, score them online, and report");
    auto a = std::make_shared<vehicle::FleetSpec>();
    AddSettingOptions(cmd, vehicle::PipelineSettings(a->pipeline));
    AddFleetShapeOptions(cmd, *a);
    cmd->add_flag("--verify", a->verify, "after the run, recompute every vehicle's frames offline and require identical "
                                         "bitstreams and detections (needs --link ideal --sync-triggers; every method)");
    cmd->add_flag("!--no-score", a->score, "do not score the detections online");
    cmd->add_option("--startup", a->startup_s, "wall seconds for processes to load and discover (default: 3 for synthetic, 5 + 1.5 per SDV otherwise)")->check(CLI::Range(0.5, 120.0));
    cmd->add_option("--payload-bytes", a->payload_bytes, "frame size of --method synthetic")->capture_default_str()->check(CLI::Range(1, 4 << 20));
    AddSettingOptions(cmd, vehicle::LinkSettings(a->link));
    cmd->add_option("--stall", a->stalls, "fault injection: SIGSTOP SDV INDEX at AT seconds, SIGCONT after FOR seconds (INDEX:AT:FOR, repeatable)");
    cmd->add_option("--skew", a->skews, "fault injection: SDV INDEX's clock runs MS sim milliseconds ahead (> 0) or behind (INDEX:MS, repeatable)");
    cmd->add_option("--kill", a->kills, "fault injection: SIGKILL SDV INDEX after SECONDS (INDEX:SECONDS, repeatable)");
    cmd->add_option("--record", a->record_dir, "each vehicle records its run as DIR/vehicle_<id>.mcap (status, fused "
                                               "objects, transforms; Foxglove opens it: docs/recording.md)");
    cmd->add_flag("--ros2-objects", a->ros2_objects, "each vehicle also publishes Autoware PredictedObjects on "
                                                     "/v2v<suffix>/vehicle_<id>/perception/object_recognition/objects (docs/integration.md)");
    cmd->add_option("--netns-prefix", a->netns_prefix, "run node i in network namespace PREFIXi (see deploy/netns/fleet_netns.sh)");
    cmd->add_option("--dds-config", a->dds_config, "vendor XML for every node (with --netns-prefix: the generated one)")->check(CLI::ExistingFile);
    cmd->add_option("--secure", a->secure_pki, "DDS Security (authenticated, access-controlled, encrypted) with the fleet PKI "
                                               "in this directory; made with deploy/security/make_fleet_pki.sh if missing; docs/security.md");
    cmd->callback([&g, a] {
      const FleetOutcome r = RunFleetOnce(g, *a, StopOnSignals());
      if (!r.all_ok) throw CommandError("some vehicles did not finish cleanly (see the table)");
      if (!r.verified) throw CommandError("the fleet's output differs from the offline reference (see the report)");
    });
  }
}

}  // namespace v2v::cli
