// Replay of recorded DDS traffic: the CDR samples of MCAP recordings (the dds/<direction>/<topic>
// channels runtime/record/node_recorder.h writes) republished onto DDS at their recorded times,
// so that a fresh receiver (`v2v node`) or a foreign DDS program is tested on traffic that was
// really sent. `v2v replay` is this, with a command line.
//
// A recording is a file: every sample is decoded (runtime/transport/cdr.h) before the replay
// starts, and one that does not decode is counted and left out, never sent. A file cut short
// is replayed up to its last whole chunk, with a warning; a corrupt one is an error.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "core/status.h"
#include "runtime/messages.h"
#include "runtime/transport/transport.h"

namespace v2v::runtime {

struct ReplaySample {
  uint64_t log_time_ns = 0;  // the recorder's clock (sim time in emulation)
  uint32_t vehicle = 0;      // whose recording
  std::string dds_topic;     // as recorded
  AnyMessage message;
};

struct ReplaySelection {
  std::string direction = "sent";  // "sent" or "received"
  std::set<uint32_t> exclude;       // vehicles whose recordings are left out
  // Publish on <base topic><suffix> instead of the recorded topic (the base is the v2v topic
  // name the recorded one starts with: v2v_features, v2v_shared_outputs, ...). Unset: as recorded.
  bool retopic = false;
  std::string topic_suffix;
};

struct ReplayLoad {
  std::vector<ReplaySample> samples;  // by log time, then file order
  uint64_t undecodable = 0;           // CDR samples that did not decode (left out)
  std::vector<std::string> warnings;  // cut files, channels that are not v2v CDR
};

StatusOr<ReplayLoad> LoadReplay(const std::vector<std::string>& files, const ReplaySelection& selection);

struct ReplayOptions {
  Vendor vendor = Vendor::kCyclone;
  TransportOptions transport;
  int64_t epoch_unix_ns = 0;  // wall clock of log time 0
  double time_scale = 1.0;    // log seconds per wall second
};

struct ReplayReport {
  uint64_t published = 0;
  uint64_t publish_errors = 0;
  uint64_t late = 0;              // published more than 20 ms after its time (the process was behind)
  double max_lateness_ms = 0;
  std::map<std::string, uint64_t> per_topic;  // published, by DDS topic
  int readers_at_start = 0;  // readers matched by the first sample's writer when it went out (0: a receiver not up yet)
  bool stopped = false;
};

// Publishes each sample at epoch + log_time / time_scale (at once, if that has passed) with the
// runtime's sensor-stream QoS, one writer per recorded vehicle and topic. `stop` ends it early; `progress` is told
// after each sample (published so far).
StatusOr<ReplayReport> ReplayOntoDds(const std::vector<ReplaySample>& samples, const ReplayOptions& options,
                                     const std::atomic<bool>* stop = nullptr,
                                     const std::function<void(uint64_t)>& progress = {});

std::string ReplayReportToJson(const ReplayLoad& load, const ReplayReport& report);

// Wall time of recorded time 0 (sim time 0 of the recorded run): `epoch_ns` if non-zero, else
// such that the first sample goes out `start_in_s` after `now_ns`. `load` holds samples.
int64_t ReplayEpochNs(const ReplayLoad& load, int64_t epoch_ns, double start_in_s, double time_scale, int64_t now_ns);
// Wall seconds from the first sample to the last.
double ReplaySpanS(const ReplayLoad& load, double time_scale);
// What a replay would publish, per topic (nothing sent: --dry-run).
ReplayReport PlanReplay(const ReplayLoad& load);

}  // namespace v2v::runtime
