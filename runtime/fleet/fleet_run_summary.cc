#include "runtime/fleet/fleet_run_summary.h"

#include <algorithm>
#include <string>

namespace v2v::runtime {

StatusOr<FleetRunSummary> SummariseFleetRun(const nlohmann::json& report) {
  // nlohmann throws on a wrong type: a file is outside input, so that is a Status here.
  try {
    if (!report.is_object() || !report.contains("totals") || !report.contains("nodes") || !report["nodes"].is_array())
      return InvalidArgumentError("not a fleet report (no totals or nodes)");
    FleetRunSummary s;
    const nlohmann::json& t = report["totals"];
    s.sdvs = report.value("sdvs", nlohmann::json::array()).size();
    uint64_t heard = 0, out_of_range = 0, fused = 0, sent_bytes = 0, sent_frames = 0;
    for (const nlohmann::json& n : report["nodes"]) {
      if (!n.contains("summary")) continue;
      const nlohmann::json& m = n.at("summary");
      uint64_t rejected = 0;
      for (const auto& [why, count] : m.at("rejected").items()) rejected += count.get<uint64_t>();
      heard += m.at("received_samples").get<uint64_t>() - std::min(rejected, m.at("received_samples").get<uint64_t>());
      const nlohmann::json& drops = m.at("link_drops");
      out_of_range += drops.value("out_of_range", uint64_t{0});
      s.queue_overflow += drops.value("queue_overflow", uint64_t{0});
      s.lost += drops.value("lost", uint64_t{0});
      fused += m.at("fused_frames").get<uint64_t>();
      s.late += m.at("window").value("late", uint64_t{0}) + m.at("window").value("stale", uint64_t{0});
      sent_bytes += m.at("sent_bytes").get<uint64_t>();
      sent_frames += m.at("sent_frames").get<uint64_t>();
    }
    s.in_range = heard > out_of_range ? heard - out_of_range : 0;
    s.on_time_share = s.in_range ? std::min(1.0, static_cast<double>(fused) / static_cast<double>(s.in_range)) : 0;
    s.bytes_per_frame = sent_frames ? static_cast<double>(sent_bytes) / static_cast<double>(sent_frames) : 0;
    s.on_air_mbps = t.at("bytes_on_air_per_s").get<double>() * 8e-6;
    s.arrival_p50_ms = t.at("arrival_latency_ms").at("p50").get<double>();
    s.arrival_p99_ms = t.at("arrival_latency_ms").at("p99").get<double>();
    s.fused_per_sweep = t.at("fused_per_sweep").get<double>();
    s.deadline_miss_rate = t.at("deadline_miss_rate").get<double>();
    s.all_ok = t.value("all_ok", false);
    if (report.contains("accuracy")) {
      s.ap50 = report["accuracy"].at("ap50").get<double>();
      s.ap70 = report["accuracy"].at("ap70").get<double>();
    }
    return s;
  } catch (const nlohmann::json::exception& e) {
    return InvalidArgumentError(std::string("not a fleet report: ") + e.what());
  }
}

}  // namespace v2v::runtime
