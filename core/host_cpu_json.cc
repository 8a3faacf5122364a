#include "core/host_cpu_json.h"

namespace v2v {

nlohmann::json HostCpuJson(const HostCpu& c) {
  return {{"cpu", c.model}, {"isa", c.isa}, {"logical_cpus", c.logical_cpus}, {"kernel_isa_cap", c.kernel_isa_cap}};
}

}  // namespace v2v
