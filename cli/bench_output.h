// How every `v2v bench` ends: the report's table on stdout, its JSON with the host it ran on
// (core/host_cpu.h: the same code runs 2x apart on hosts of the same size, so no number goes
// out without it) written to OUT.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "core/bench_report.h"
#include "core/host_cpu.h"

namespace v2v::cli {

// `h`: this host now, or one described earlier (before a benchmark pinned itself to one CPU).
inline nlohmann::json HostJson(const HostCpu& h = DescribeHostCpu()) {
  return {{"cpu", h.model}, {"isa", h.isa}, {"logical_cpus", h.logical_cpus}};
}

// Prints the table, adds "host" to the JSON and writes it to `out` (nothing when empty).
// Throws CommandError when the file cannot be written.
void EmitBenchReport(const BenchReport& r, const std::string& out, const HostCpu& host = DescribeHostCpu(), int indent = 1);
void EmitBenchReport(nlohmann::json j, const std::string& table, const std::string& out, const HostCpu& host = DescribeHostCpu(),
                     int indent = 1);

}  // namespace v2v::cli
