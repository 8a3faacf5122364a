// What `v2v bench transport` and `v2v bench security` report, from TransportProbe runs
// (transport_probe.h): one-way latency and loss for both vendors and several frame sizes,
// through the v2v Transport against the raw vendor path in the same run (overhead = ours /
// raw median), and plain against DDS Security in alternating runs (latency and CPU ratios).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "core/bench_report.h"
#include "core/setting.h"
#include "core/status.h"
#include "runtime/bench/transport_probe.h"

namespace v2v::runtime {

struct TransportBenchOptions {
  std::vector<size_t> sizes{30'000, 300'000, 1'000'000, 3'000'000};
  int frames = 50;      // per run, at 10 Hz
  int repeats = 1;      // security: alternating plain / secure runs per vendor and size
  std::string pki;         // security: the fleet PKI directory
  std::string pki_script;  // security: deploy/security/make_fleet_pki.sh, run on `pki` first ("" = the PKI exists)
  std::string topic_prefix = "bench";  // runs' topics: <prefix>_<vendor>_<size>_...
};
// --frames, --repeats (security), --pki (security) (core/setting.h); the sizes are a list
// the CLI parses (ParseFrameSizes).
std::vector<Setting> TransportBenchSettings(TransportBenchOptions& o, bool security);

// "30000,300000" -> sizes; each in 1..4 MiB.
StatusOr<std::vector<size_t>> ParseFrameSizes(const std::string& text);

// Reports: docs/bench/transport.json / security.json; a table row per run (transport) or per
// mode (security). `progress(done, total)` after each probe run. The first failing probe's error is returned.
StatusOr<BenchReport> BenchTransport(const TransportBenchOptions& o, const ProbePeerCommand& peer,
                                              const std::function<void(int, int)>& progress = nullptr);
// Topics are v2v_features_<prefix>_... (what the fleet's permissions grant).
StatusOr<BenchReport> BenchSecurity(const TransportBenchOptions& o, const ProbePeerCommand& peer,
                                             const std::function<void(int, int)>& progress = nullptr);

}  // namespace v2v::runtime
