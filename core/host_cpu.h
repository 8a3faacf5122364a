// The CPU a measurement ran on, for every timing report: the same code runs 2x apart on
// hosts of the same size (AVX-512 or not), so a number without its host cannot be compared.
#pragma once

#include <string>

namespace v2v {

struct HostCpu {
  std::string model;    // /proc/cpuinfo "model name", or "unknown"
  std::string isa;      // the widest x86 vector extension present: avx512f, avx2, avx, sse4_2, or "other"
  int logical_cpus = 0;  // online CPUs this process may run on
  // The math libraries' ISA when the environment caps it below the CPU's, as each library
  // reads it: "ONEDNN_MAX_CPU_ISA=AVX2 ATEN_CPU_CAPABILITY=avx2" (either alone when only one
  // is set); "" when neither is. How this host measures the kernels of one without AVX-512.
  std::string kernel_isa_cap;
};

HostCpu DescribeHostCpu();
// KernelIsaCap of DescribeHostCpu, read from the environment now.
std::string KernelIsaCap();
// Whether oneDNN is capped (ONEDNN_MAX_CPU_ISA, or its older name DNNL_MAX_CPU_ISA) below
// AVX512_CORE_BF16, the first ISA it multiplies bfloat16 on natively.
bool OneDnnCappedBelowBf16();
// "AMD EPYC 7B13 (avx2, 2 CPUs)"; capped: "AMD EPYC 9B14 (avx512f, kernels capped at
// ONEDNN_MAX_CPU_ISA=AVX2 ATEN_CPU_CAPABILITY=avx2, 2 CPUs)".
std::string ToString(const HostCpu& c);

}  // namespace v2v
