// FleetRunSummary: what a sweep of fleets (`v2v stress`) reads off one fleet's report.json —
// the traffic, how much of what the link had to carry was fused in time, latencies, accuracy.
// Delivery: of the frames a node accepted from senders in range (received − rejected −
// out of range), the share fused (a frame is fused at most once per receiver sweep; the rest
// were dropped by the channel, arrived after a deadline, or were on the air at the end).
#pragma once

#include <cstddef>
#include <cstdint>

#include <nlohmann/json.hpp>

#include "core/status.h"

namespace v2v::runtime {

struct FleetRunSummary {
  size_t sdvs = 0;
  double bytes_per_frame = 0;  // sent bytes / sent frames over the nodes
  double on_air_mbps = 0;
  uint64_t in_range = 0, queue_overflow = 0, lost = 0, late = 0;  // late: after a deadline (window late + stale)
  double on_time_share = 0;                                      // fused / in_range, at most 1
  double arrival_p50_ms = 0, arrival_p99_ms = 0;
  double fused_per_sweep = 0, deadline_miss_rate = 0;
  double ap50 = 0, ap70 = 0;  // 0 when the run was not scored
  bool all_ok = false;
};

// kInvalidArgument naming the field when `report` is not a fleet report (a node without a
// summary — one that crashed — counts for nothing; it is not an error).
StatusOr<FleetRunSummary> SummariseFleetRun(const nlohmann::json& report);

}  // namespace v2v::runtime
