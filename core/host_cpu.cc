#include "core/host_cpu.h"

#include <sched.h>

#include <fstream>

namespace v2v {

HostCpu DescribeHostCpu() {
  HostCpu c;
  c.model = "unknown";
  c.isa = "other";
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  bool have_model = false, have_flags = false;
  while (std::getline(in, line) && !(have_model && have_flags)) {
    const size_t colon = line.find(':');
    if (colon == std::string::npos) continue;
    const std::string key = line.substr(0, line.find_last_not_of(" \t", colon - 1) + 1);
    const std::string value = colon + 2 <= line.size() ? line.substr(colon + 2) : "";
    if (key == "model name" && !have_model) {
      c.model = value;
      have_model = true;
    } else if (key == "flags" && !have_flags) {
      const std::string f = " " + value + " ";
      for (const char* isa : {"avx512f", "avx2", "avx", "sse4_2"})
        if (f.find(std::string(" ") + isa + " ") != std::string::npos) {
          c.isa = isa;
          break;
        }
      have_flags = true;
    }
  }
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) == 0) c.logical_cpus = CPU_COUNT(&set);
  return c;
}

std::string ToString(const HostCpu& c) {
  return c.model + " (" + c.isa + ", " + std::to_string(c.logical_cpus) + " CPUs)";
}

}  // namespace v2v
