#include "cli/bench_output.h"

#include <cstdio>
#include <filesystem>

#include "cli/commands.h"
#include "core/atomic_file.h"

namespace v2v::cli {

void CheckBenchOut(const std::string& out) {
  if (out.empty()) return;
  const std::filesystem::path p(out);
  std::error_code ec;
  if (std::filesystem::is_directory(p, ec)) throw CommandError("--out " + out + " is a directory; name the JSON file to write");
  const std::filesystem::path dir = p.parent_path();
  if (!dir.empty() && !std::filesystem::is_directory(dir, ec))
    throw CommandError("--out " + out + ": there is no directory " + dir.string() +
                       " here (the default is relative to the repository root); pass --out FILE, or --out '' for none");
}

void EmitBenchReport(const BenchReport& r, const std::string& out, const HostCpu& host, int indent) {
  EmitBenchReport(nlohmann::json::parse(r.json), r.table, out, host, indent);
}

void EmitBenchReport(nlohmann::json j, const std::string& table, const std::string& out, const HostCpu& host, int indent) {
  std::printf("%s", table.c_str());
  if (out.empty()) return;
  j["host"] = HostCpuJson(host);
  Check(WriteFileAtomically(out, j.dump(indent) + "\n"));
  std::printf("wrote %s\n", out.c_str());
}

}  // namespace v2v::cli
