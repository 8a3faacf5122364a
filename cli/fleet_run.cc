#include "cli/fleet_run.h"

#include <unistd.h>

#include <cstdio>
#include <iostream>

namespace v2v::cli {

FleetOutcome RunFleetOnce(const GlobalOptions& g, vehicle::FleetSpec f, const std::atomic<bool>* interrupt) {
  f.node_binary = SelfBinary();
  if (f.config.empty()) f.config = g.config_path;  // a fleet spec file names its own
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
