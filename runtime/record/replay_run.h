// One `v2v replay`: recordings loaded (runtime/record/dds_replay.h), checked, planned and,
// unless a dry run, republished onto DDS. Its settings are declared once (core/setting.h)
// for the CLI's flags.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/setting.h"
#include "core/status.h"

namespace v2v::runtime {

struct ReplayRequest {
  std::vector<std::string> files;  // MCAP recordings
  std::string direction = "sent";
  std::vector<uint32_t> exclude;  // vehicles left out
  bool retopic = false;           // publish on the v2v topic names + topic_suffix instead of the recorded ones
  std::string topic_suffix;
  int64_t epoch_ns = 0;  // 0: the first sample start_in_s from now
  double start_in_s = 2.0;
  double time_scale = 1.0;
  std::string dds = "cyclone";
  std::string dds_config;  // "" = the built-in loopback config
  int domain = 0;
  bool dry_run = false;  // load, decode, plan; publish nothing
};

// Every setting but the files (the command's positional arguments) and retopic (set when
// --topic-suffix is given at all, "" included).
std::vector<Setting> ReplaySettings(ReplayRequest& r);

struct ReplayRunCallbacks {
  std::function<void(const std::string& line)> log;        // warnings and what is about to happen
  std::function<void(uint64_t done, uint64_t total)> progress;  // samples published
};

struct ReplayRunResult {
  std::string report_json;      // what was (dry run: would be) published, per topic
  uint64_t publish_errors = 0;  // samples that failed to publish (the report counts them too)
};

// Errors: unreadable recordings, nothing to replay (unless a dry run), a vendor that does not start.
StatusOr<ReplayRunResult> RunReplay(const ReplayRequest& r, const std::atomic<bool>* stop, const ReplayRunCallbacks& callbacks = {});

}  // namespace v2v::runtime
