// `v2v node` (one SDV process) and `v2v fleet` (the launcher).
#include <cstdio>
#include <memory>
#include <tuple>

#include "cli/commands.h"
#include "cli/fleet_run.h"
#include "cli/setting_options.h"
#include "vehicle/node_settings.h"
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
    auto s = vehicle::ReadNodeSpec(f.spec_file);
    Check(s.status());
    RequireOnlySpec(cmd, g, f.spec_file, s->config);
    return *s;
  }
  if (cmd->count("--id") == 0) throw CommandError("--id is required (or --spec FILE)");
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
    cmd->callback([&g, flags, cmd] { RunNode(g, *flags, cmd); });
  }
  {
    auto* cmd = app.add_subcommand("fleet", "run N SDV processes on one host, score them online, and report");
    auto a = std::make_shared<vehicle::FleetSpec>();
    auto spec_file = std::make_shared<std::string>();
    cmd->add_option("--spec", *spec_file, "run the fleet spec in this JSON file (what each run writes to OUT/fleet.json) instead of "
                    "these flags")->check(CLI::ExistingFile);
    AddSettingOptions(cmd, vehicle::PipelineSettings(a->pipeline));
    AddSettingOptions(cmd, vehicle::FleetSettings(*a));
    AddSettingOptions(cmd, vehicle::LinkSettings(a->link));
    cmd->callback([&g, a, spec_file, cmd] {
      if (!spec_file->empty()) {
        auto s = vehicle::ReadFleetSpec(*spec_file);
        Check(s.status());
        RequireOnlySpec(cmd, g, *spec_file, s->config);
        *a = *s;
      }
      const FleetOutcome r = RunFleetOnce(g, *a, StopOnSignals());
      if (!r.all_ok) throw CommandError("some vehicles did not finish cleanly (see the table)");
      if (!r.verified) throw CommandError("the fleet's output differs from the offline reference (see the report)");
    });
  }
}

}  // namespace v2v::cli
