// The host a benchmark ran on, as every `v2v bench` JSON records it (core/host_cpu.h): the
// same code runs 2x apart on hosts of the same size, so no number goes out without it.
#pragma once

#include <nlohmann/json.hpp>

#include "core/host_cpu.h"

namespace v2v::cli {

// `h`: this host now, or one described earlier (before a benchmark pinned itself to one CPU).
inline nlohmann::json HostJson(const HostCpu& h = DescribeHostCpu()) {
  return {{"cpu", h.model}, {"isa", h.isa}, {"logical_cpus", h.logical_cpus}};
}

}  // namespace v2v::cli
