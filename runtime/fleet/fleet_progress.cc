#include "runtime/fleet/fleet_progress.h"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

namespace v2v::runtime {

FleetProgressTracker::FleetProgressTracker(std::vector<std::string> paths, uint64_t sweeps_total, double late_ms)
    : late_ms_(late_ms) {
  for (std::string& p : paths) files_.push_back({std::move(p), 0});
  p_.sweeps_total = sweeps_total;
}

FleetProgress FleetProgressTracker::Poll(double elapsed_s) {
  for (Followed& f : files_) {
    std::ifstream in(f.path, std::ios::binary);
    if (!in) continue;
    in.seekg(static_cast<std::streamoff>(f.offset));
    std::string line;
    while (std::getline(in, line)) {
      if (in.eof()) break;  // no newline yet: a line still being written
      f.offset += line.size() + 1;
      const nlohmann::json j = nlohmann::json::parse(line, nullptr, false);
      if (!j.is_object() || j.value("type", "") != "sweep") continue;
      ++p_.sweeps_done;
      fused_ += j.value("fused", 0u);
      if (j.value("lateness_ms", 0.0) > late_ms_) ++p_.late_sweeps;
      p_.sim_s = std::max(p_.sim_s, static_cast<double>(j.value("t_ns", int64_t{0})) * 1e-9);
    }
  }
  p_.elapsed_s = elapsed_s;
  if (p_.sweeps_done > 0 && first_sweep_elapsed_s_ < 0) first_sweep_elapsed_s_ = elapsed_s;
  p_.fused_per_sweep = p_.sweeps_done ? static_cast<double>(fused_) / static_cast<double>(p_.sweeps_done) : 0;
  const double running = elapsed_s - first_sweep_elapsed_s_;
  p_.eta_s = p_.sweeps_done > 0 && running > 0
                 ? running * static_cast<double>(p_.sweeps_total - std::min(p_.sweeps_total, p_.sweeps_done)) /
                       static_cast<double>(p_.sweeps_done)
                 : -1;
  return p_;
}

std::string ToString(const FleetProgress& p) {
  char eta[32] = "?";
  if (p.eta_s >= 0) std::snprintf(eta, sizeof eta, "%dm%02ds", static_cast<int>(p.eta_s) / 60, static_cast<int>(p.eta_s) % 60);
  char buf[256];
  std::snprintf(buf, sizeof buf, "sim %.1f s | sweeps %llu/%llu (%.0f %%) | fused/sweep %.2f | late sweeps %llu | ETA %s", p.sim_s,
                static_cast<unsigned long long>(p.sweeps_done), static_cast<unsigned long long>(p.sweeps_total),
                p.sweeps_total ? 100.0 * static_cast<double>(p.sweeps_done) / static_cast<double>(p.sweeps_total) : 0.0,
                p.fused_per_sweep, static_cast<unsigned long long>(p.late_sweeps), eta);
  return buf;
}

}  // namespace v2v::runtime
