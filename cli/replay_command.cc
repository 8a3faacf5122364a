// `v2v replay`: a fleet's recorded DDS traffic (`v2v fleet --record DIR`) republished onto DDS
// at its recorded timing, for a fresh receiver or a foreign DDS program (runtime/record/dds_replay.h).
#include <atomic>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "cli/progress_bar.h"
#include "runtime/record/dds_replay.h"
#include "runtime/sim_clock.h"

namespace v2v::cli {
namespace {

struct ReplayArgs {
  std::vector<std::string> files;
  std::string direction = "sent";
  std::vector<uint32_t> exclude;
  std::string topic_suffix;
  int64_t epoch_ns = 0;
  double start_in_s = 2.0;
  double time_scale = 1.0;
  std::string dds = "cyclone";
  std::string dds_config;
  int domain = 0;
  bool dry_run = false;
};

void RunReplay(const ReplayArgs& a, CLI::App* cmd) {
  runtime::ReplaySelection sel;
  sel.direction = a.direction;
  sel.exclude.insert(a.exclude.begin(), a.exclude.end());
  sel.retopic = cmd->count("--topic-suffix") > 0;
  sel.topic_suffix = a.topic_suffix;
  auto load = runtime::LoadReplay(a.files, sel);
  Check(load.status());
  for (const std::string& w : load->warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  if (load->undecodable > 0)
    std::fprintf(stderr, "warning: %llu recorded samples do not decode as their CDR type; left out\n",
                 static_cast<unsigned long long>(load->undecodable));
  if (load->samples.empty() && a.dry_run) {
    std::printf("%s\n", runtime::ReplayReportToJson(*load, runtime::ReplayReport{}).c_str());
    return;
  }
  if (load->samples.empty()) throw CommandError("replay: no " + a.direction + " v2v DDS samples in the recordings "
                                                "(record with `v2v fleet --record DIR` or `v2v node --mcap FILE`)");
  runtime::ReplayOptions o;
  auto vendor = runtime::ParseVendor(a.dds);
  Check(vendor.status());
  o.vendor = *vendor;
  o.transport.domain_id = a.domain;
  o.transport.config_file = a.dds_config;
  o.time_scale = a.time_scale;
  o.epoch_unix_ns = runtime::ReplayEpochNs(*load, a.epoch_ns, a.start_in_s, a.time_scale, runtime::SimClock::WallNowNs());
  std::fprintf(stderr, "replay: %zu samples from %zu recordings over %.1f s, epoch %lld (pass --epoch-ns %lld to a `v2v node` "
               "that should receive them in step)\n", load->samples.size(), a.files.size(), runtime::ReplaySpanS(*load, a.time_scale),
               static_cast<long long>(o.epoch_unix_ns), static_cast<long long>(o.epoch_unix_ns));
  if (a.dry_run) {
    std::printf("%s\n", runtime::ReplayReportToJson(*load, runtime::PlanReplay(*load)).c_str());
    return;
  }
  const std::atomic<bool>* stop = StopOnSignals();
  ProgressBar bar("replay", static_cast<int>(load->samples.size()));
  auto report = runtime::ReplayOntoDds(load->samples, o, stop, [&](uint64_t n) { bar.Update(static_cast<int>(n)); });
  bar.Finish();
  Check(report.status());
  std::printf("%s\n", runtime::ReplayReportToJson(*load, *report).c_str());
  if (report->publish_errors > 0) throw CommandError("replay: " + std::to_string(report->publish_errors) + " samples failed to publish");
}

}  // namespace

void AddReplayCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("replay", "republish recorded DDS samples (MCAP from `v2v fleet --record`) onto DDS at their "
                                           "recorded timing, for a fresh receiver or another DDS program");
  auto a = std::make_shared<ReplayArgs>();
  cmd->add_option("files", a->files, "MCAP recordings (e.g. DIR/vehicle_*.mcap)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--direction", a->direction, "which samples: those the vehicles sent, or those they received")
      ->capture_default_str()->check(CLI::IsMember({"sent", "received"}));
  cmd->add_option("--exclude", a->exclude, "leave out these vehicles' recordings (e.g. the one a fresh node replaces)")->delimiter(',');
  cmd->add_option("--topic-suffix", a->topic_suffix, "publish on the v2v topic names with this suffix instead of the recorded "
                                                     "ones (\"\" for the plain names)");
  cmd->add_option("--epoch-ns", a->epoch_ns, "unix ns of recorded time 0 (default: the first sample --start-in seconds from now)");
  cmd->add_option("--start-in", a->start_in_s, "seconds before the first sample, for receivers to start and discover")
      ->capture_default_str()->check(CLI::Range(0.0, 600.0));
  cmd->add_option("--time-scale", a->time_scale, "recorded seconds per wall second")->capture_default_str()->check(CLI::Range(0.01, 100.0));
  cmd->add_option("--dds", a->dds, "cyclone or fastdds")->capture_default_str()->check(CLI::IsMember({"cyclone", "fastdds"}));
  cmd->add_option("--dds-config", a->dds_config, "vendor XML (default: the built-in loopback config, deploy/dds/)")->check(CLI::ExistingFile);
  cmd->add_option("--domain", a->domain, "DDS domain id")->capture_default_str()->check(CLI::Range(0, 230));
  cmd->add_flag("--dry-run", a->dry_run, "read and decode the recordings, report, publish nothing");
  cmd->callback([a, cmd] { RunReplay(*a, cmd); });
}

}  // namespace v2v::cli
