// The CPU a measurement ran on, for every timing report: the same code runs 2x apart on
// hosts of the same size (AVX-512 or not), so a number without its host cannot be compared.
#pragma once

#include <string>

namespace v2v {

struct HostCpu {
  std::string model;    // /proc/cpuinfo "model name", or "unknown"
  std::string isa;      // the widest x86 vector extension present: avx512f, avx2, avx, sse4_2, or "other"
  int logical_cpus = 0;  // online CPUs this process may run on
};

HostCpu DescribeHostCpu();
// "AMD EPYC 7B13 (avx2, 2 CPUs)".
std::string ToString(const HostCpu& c);

}  // namespace v2v
