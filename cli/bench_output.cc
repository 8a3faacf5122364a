#include "cli/bench_output.h"

#include <cstdio>

#include "cli/commands.h"
#include "core/atomic_file.h"

namespace v2v::cli {

void EmitBenchReport(const BenchReport& r, const std::string& out, const HostCpu& host, int indent) {
  EmitBenchReport(nlohmann::json::parse(r.json), r.table, out, host, indent);
}

void EmitBenchReport(nlohmann::json j, const std::string& table, const std::string& out, const HostCpu& host, int indent) {
  std::printf("%s", table.c_str());
  if (out.empty()) return;
  j["host"] = HostJson(host);
  Check(WriteFileAtomically(out, j.dump(indent) + "\n"));
  std::printf("wrote %s\n", out.c_str());
}

}  // namespace v2v::cli
