// The JSON form of HostCpu: the "host" object of every report that carries a timing (the
// benches' JSON, the fleet's report.json), so each number names the CPU it ran on.
#pragma once

#include <nlohmann/json.hpp>

#include "core/host_cpu.h"

namespace v2v {

// {"cpu": model, "isa": widest vector extension, "logical_cpus": n, "kernel_isa_cap": the
// environment's cap on the math libraries' ISA, "" if none}.
nlohmann::json HostCpuJson(const HostCpu& c);

}  // namespace v2v
