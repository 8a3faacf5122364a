#include "core/host_cpu.h"

#include <sched.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <fstream>
#include <utility>

namespace v2v {
namespace {

std::string Env(const char* name) {
  const char* v = std::getenv(name);
  return v ? v : "";
}

// oneDNN's cap: ONEDNN_MAX_CPU_ISA, else the name it had before (DNNL_MAX_CPU_ISA).
std::pair<std::string, std::string> OneDnnCap() {
  for (const char* name : {"ONEDNN_MAX_CPU_ISA", "DNNL_MAX_CPU_ISA"}) {
    const std::string v = Env(name);
    if (!v.empty()) return {name, v};
  }
  return {};
}

}  // namespace

std::string KernelIsaCap() {
  std::string cap;
  const auto [onednn_name, onednn] = OneDnnCap();
  if (!onednn.empty()) cap = onednn_name + "=" + onednn;
  const std::string aten = Env("ATEN_CPU_CAPABILITY");
  if (!aten.empty()) cap += (cap.empty() ? "" : " ") + std::string("ATEN_CPU_CAPABILITY=") + aten;
  return cap;
}

bool OneDnnCappedBelowBf16() {
  std::string v = OneDnnCap().second;
  std::transform(v.begin(), v.end(), v.begin(), [](unsigned char ch) { return static_cast<char>(std::toupper(ch)); });
  // oneDNN's names of the ISAs below AVX512_CORE_BF16 (an unknown name caps nothing, as in
  // oneDNN, which ignores it).
  for (const char* below : {"SSE41", "AVX", "AVX2", "AVX2_VNNI", "AVX2_VNNI_2", "AVX512_CORE", "AVX512_CORE_VNNI"})
    if (v == below) return true;
  return false;
}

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
  c.kernel_isa_cap = KernelIsaCap();
  return c;
}

std::string ToString(const HostCpu& c) {
  const std::string cap = c.kernel_isa_cap.empty() ? "" : ", kernels capped at " + c.kernel_isa_cap;
  return c.model + " (" + c.isa + cap + ", " + std::to_string(c.logical_cpus) + " CPUs)";
}

}  // namespace v2v
