#include "cli/fleet_run.h"

#include <unistd.h>

#include <cstdio>
#include <iostream>

namespace v2v::cli {

void AddFleetShapeOptions(CLI::App* cmd, vehicle::FleetSpec& f) {
  cmd->add_option("--seed", f.seed, "scenario (V2V-Sim snippet seed)")->capture_default_str();
  cmd->add_option("--sdvs", f.sdvs, "SDVs per fleet (the recording vehicle + its nearest candidates)")->capture_default_str()->check(CLI::Range(1, 64));
  cmd->add_option("--first-frame", f.first_frame, "first frame")->capture_default_str()->check(CLI::NonNegativeNumber);
  cmd->add_option("--frames", f.frames, "sweeps per vehicle")->capture_default_str()->check(CLI::PositiveNumber);
  cmd->add_option("--time-scale", f.time_scale, "sim seconds per wall second")->capture_default_str()->check(CLI::Range(0.01, 100.0));
  cmd->add_option("--dds", f.dds, "cyclone, fastdds or mixed")->capture_default_str()->check(CLI::IsMember({"cyclone", "fastdds", "mixed"}));
  cmd->add_option("--out", f.out, "output directory (metrics, logs, report.json)")->capture_default_str();
  cmd->add_option("--topic-suffix", f.topic_suffix, "appended to topic names (isolates concurrent fleets)");
}

FleetOutcome RunFleetOnce(const GlobalOptions& g, vehicle::FleetSpec f, const std::atomic<bool>* interrupt) {
  f.node_binary = SelfBinary();
  f.config = g.config_path;
  f.pki_script = std::string(V2V_SOURCE_DIR) + "/deploy/security/make_fleet_pki.sh";
  // A live line while the nodes run: redrawn in place on a terminal, every 10 s otherwise.
  const bool tty = isatty(fileno(stderr));
  double next_log_s = 10;
  vehicle::FleetRunCallbacks cb;
  cb.log = [](const std::string& line) {
    std::printf("%s\n", line.c_str());
    std::fflush(stdout);
  };
  cb.progress = [&](const runtime::FleetProgress& p) {
    if (tty) {
      std::fprintf(stderr, "\r\033[Kfleet: %s", runtime::ToString(p).c_str());
    } else if (p.elapsed_s >= next_log_s) {
      std::fprintf(stderr, "fleet: %s\n", runtime::ToString(p).c_str());
      next_log_s = p.elapsed_s + 10;
    }
    std::fflush(stderr);
  };
  auto r = vehicle::RunFleetSpec(f, interrupt, cb);
  if (tty) std::fprintf(stderr, "\n");
  Check(r.status());
  std::cout << r->table << "report: " << f.out << "/report.json\n";
  std::cout.flush();
  return {nlohmann::json::parse(r->report_json, nullptr, false), r->all_ok, r->verified};
}

}  // namespace v2v::cli
