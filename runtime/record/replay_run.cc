#include "runtime/record/replay_run.h"

#include <cstdio>

#include "runtime/record/dds_replay.h"
#include "runtime/sim_clock.h"

namespace v2v::runtime {

std::vector<Setting> ReplaySettings(ReplayRequest& r) {
  return {
      Setting("direction", "--direction", "which samples: those the vehicles sent, or those they received", &r.direction)
          .OneOf({"sent", "received"}),
      Setting("exclude", "--exclude", "leave out these vehicles' recordings (e.g. the one a fresh node replaces)", &r.exclude),
      Setting("topic_suffix", "--topic-suffix",
              "publish on the v2v topic names with this suffix instead of the recorded ones (\"\" for the plain names)", &r.topic_suffix)
          .EmptyIsNone(),
      Setting("epoch_ns", "--epoch-ns", "unix ns of recorded time 0 (default: the first sample --start-in seconds from now)", &r.epoch_ns)
          .Unset(0),
      Setting("start_in_s", "--start-in", "seconds before the first sample, for receivers to start and discover", &r.start_in_s)
          .Range(0, 600),
      Setting("time_scale", "--time-scale", "recorded seconds per wall second", &r.time_scale).Range(0.01, 100),
      Setting("dds", "--dds", "cyclone or fastdds", &r.dds).OneOf({"cyclone", "fastdds"}),
      Setting("dds_config", "--dds-config", "vendor XML (default: the built-in loopback config, deploy/dds/)", &r.dds_config)
          .Exists(Setting::Path::kExistingFile),
      Setting("domain", "--domain", "DDS domain id", &r.domain).Range(0, 230),
      Setting("dry_run", "--dry-run", "read and decode the recordings, report, publish nothing", &r.dry_run),
  };
}

StatusOr<ReplayRunResult> RunReplay(const ReplayRequest& r, const std::atomic<bool>* stop, const ReplayRunCallbacks& cb) {
  auto log = [&](const std::string& line) {
    if (cb.log) cb.log(line);
  };
  ReplaySelection sel;
  sel.direction = r.direction;
  sel.exclude.insert(r.exclude.begin(), r.exclude.end());
  sel.retopic = r.retopic;
  sel.topic_suffix = r.topic_suffix;
  V2V_ASSIGN_OR_RETURN(const ReplayLoad load, LoadReplay(r.files, sel));
  for (const std::string& w : load.warnings) log("warning: " + w);
  if (load.undecodable > 0)
    log("warning: " + std::to_string(load.undecodable) + " recorded samples do not decode as their CDR type; left out");
  if (load.samples.empty() && r.dry_run) return ReplayRunResult{ReplayReportToJson(load, ReplayReport{}), 0};
  if (load.samples.empty())
    return NotFoundError("replay: no " + r.direction + " v2v DDS samples in the recordings (record with `v2v fleet --record DIR` or "
                         "`v2v node --mcap FILE`)");
  ReplayOptions o;
  V2V_ASSIGN_OR_RETURN(o.vendor, ParseVendor(r.dds));
  o.transport.domain_id = r.domain;
  o.transport.config_file = r.dds_config;
  o.time_scale = r.time_scale;
  o.epoch_unix_ns = ReplayEpochNs(load, r.epoch_ns, r.start_in_s, r.time_scale, SimClock::WallNowNs());
  char line[256];
  std::snprintf(line, sizeof line, "replay: %zu samples from %zu recordings over %.1f s, epoch %lld (pass --epoch-ns %lld to a `v2v node` "
                "that should receive them in step)", load.samples.size(), r.files.size(), ReplaySpanS(load, r.time_scale),
                static_cast<long long>(o.epoch_unix_ns), static_cast<long long>(o.epoch_unix_ns));
  log(line);
  if (r.dry_run) return ReplayRunResult{ReplayReportToJson(load, PlanReplay(load)), 0};
  const uint64_t total = load.samples.size();
  V2V_ASSIGN_OR_RETURN(const ReplayReport report, ReplayOntoDds(load.samples, o, stop, [&](uint64_t n) {
    if (cb.progress) cb.progress(n, total);
  }));
  return ReplayRunResult{ReplayReportToJson(load, report), report.publish_errors};
}

}  // namespace v2v::runtime
