// `v2v stress` (vehicle/stress_sweep.h): fleets swept along one axis for several methods.
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include "aggregation/method_settings.h"
#include "cli/commands.h"
#include "cli/fleet_run.h"
#include "cli/setting_options.h"
#include "vehicle/node_settings.h"
#include "vehicle/stress_sweep.h"

namespace v2v::cli {
namespace {

struct StressArgs {
  vehicle::StressSweepOptions sweep;
  bool from_reports = false;  // rebuild the table and plots from an earlier sweep's reports
};

void RunStress(const GlobalOptions& g, StressArgs a) {
  const std::atomic<bool>* stop = StopOnSignals();
  a.sweep.run_tag = std::to_string(::getpid());
  a.sweep.fleet.config = g.config_path;  // stress.json records it
  auto md = vehicle::RunStressSweep(a.sweep, [&](const vehicle::FleetSpec& f, int k, int total) -> StatusOr<nlohmann::json> {
    if (stop->load()) return FailedPreconditionError("interrupted");
    std::printf("\n[stress %d/%d] %s (%s %s)\n", k + 1, total, f.pipeline.method.c_str(), a.sweep.axis.c_str(),
                std::filesystem::path(f.out).filename().c_str());
    if (a.from_reports) std::printf("(from %s/report.json)\n", f.out.c_str());
    std::fflush(stdout);
    return a.from_reports ? vehicle::ReadStressPointReport(f) : RunFleetOnce(g, f, stop).report;
  });
  Check(md.status());
  std::cout << "\n" << *md << "written: " << a.sweep.fleet.out << "/stress.{json,md}, stress_delivered.png, stress_ap.png\n";
}

}  // namespace

void AddStressCommand(CLI::App& app, const GlobalOptions& g) {
  auto* cmd = app.add_subcommand("stress", "sweep real fleets along one axis (rate, range, loss, SDVs, window, jitter, codec lambda) for several methods (JSON, table, plots)");
  auto a = std::make_shared<StressArgs>();
  a->sweep.fleet.sdvs = 7;
  a->sweep.fleet.frames = 30;
  a->sweep.fleet.time_scale = 0.08;
  a->sweep.fleet.out = "out/stress";
  AddSettingOptions(cmd, OnlySettings(vehicle::FleetSettings(a->sweep.fleet),
                                      {"seed", "sdvs", "first_frame", "frames", "time_scale", "dds", "out", "topic_suffix"}));
  AddSettingOptions(cmd, vehicle::StressSettings(a->sweep));
  // The link's settings the axes do not sweep (each axis overrides its own).
  AddSettingOptions(cmd, OnlySettings(vehicle::LinkSettings(a->sweep.fleet.link), {"rate_mbps", "window_ms", "fragment_loss", "range_m"}));
  cmd->add_flag("--from-reports", a->from_reports, "do not run: rebuild stress.json, the table and plots from the reports in --out");
  AddSettingOptions(cmd, aggregation::MethodSettings(a->sweep.fleet.pipeline.options));
  cmd->callback([&g, a] { RunStress(g, *a); });
}

}  // namespace v2v::cli
