// The host a timing names: what it reports, and the environment's cap on the math libraries'
// ISA (how this host measures the kernels of a CPU without AVX-512) — reported with every
// timing, and a oneDNN cap below AVX512_CORE_BF16 makes bf16 non-native (auto picks fp32).
#include <gtest/gtest.h>

#include <cstdlib>
#include <optional>
#include <string>

#include "core/host_cpu.h"
#include "core/host_cpu_json.h"
#include "core/inference_precision.h"

namespace v2v {
namespace {

// Sets the cap variables for one test and restores what was there.
class IsaCapEnv {
 public:
  IsaCapEnv() {
    for (int i = 0; i < 3; ++i) {
      const char* v = std::getenv(kNames[i]);
      saved_[i] = v ? std::optional<std::string>(v) : std::nullopt;
      unsetenv(kNames[i]);
    }
  }
  ~IsaCapEnv() {
    for (int i = 0; i < 3; ++i) {
      if (saved_[i]) {
        setenv(kNames[i], saved_[i]->c_str(), 1);
      } else {
        unsetenv(kNames[i]);
      }
    }
  }
  static void Set(const char* name, const char* value) { setenv(name, value, 1); }

 private:
  static constexpr const char* kNames[3] = {"ONEDNN_MAX_CPU_ISA", "DNNL_MAX_CPU_ISA", "ATEN_CPU_CAPABILITY"};
  std::optional<std::string> saved_[3];
};

TEST(HostCpuTest, DescribesTheCpuItRunsOn) {
  IsaCapEnv env;
  const HostCpu c = DescribeHostCpu();
  EXPECT_FALSE(c.model.empty());
  EXPECT_GE(c.logical_cpus, 1);
  EXPECT_TRUE(c.isa == "avx512f" || c.isa == "avx2" || c.isa == "avx" || c.isa == "sse4_2" || c.isa == "other") << c.isa;
  EXPECT_EQ(c.kernel_isa_cap, "");
  EXPECT_EQ(ToString(c).find("capped"), std::string::npos) << ToString(c);
  const nlohmann::json j = HostCpuJson(c);
  EXPECT_EQ(j.at("cpu"), c.model);
  EXPECT_EQ(j.at("logical_cpus"), c.logical_cpus);
  EXPECT_EQ(j.at("kernel_isa_cap"), "");
}

TEST(HostCpuTest, ReportsTheEnvironmentsIsaCap) {
  IsaCapEnv env;
  const bool native = CpuHasNativeBf16();
  IsaCapEnv::Set("ONEDNN_MAX_CPU_ISA", "AVX2");
  IsaCapEnv::Set("ATEN_CPU_CAPABILITY", "avx2");
  const HostCpu c = DescribeHostCpu();
  EXPECT_EQ(c.kernel_isa_cap, "ONEDNN_MAX_CPU_ISA=AVX2 ATEN_CPU_CAPABILITY=avx2");
  EXPECT_NE(ToString(c).find("kernels capped at ONEDNN_MAX_CPU_ISA=AVX2 ATEN_CPU_CAPABILITY=avx2"), std::string::npos) << ToString(c);
  EXPECT_EQ(HostCpuJson(c).at("kernel_isa_cap"), c.kernel_isa_cap);
  // bf16 would be emulated: not native, auto is fp32 and bf16 an error; int8's float part fp32.
  EXPECT_TRUE(OneDnnCappedBelowBf16());
  EXPECT_FALSE(CpuHasNativeBf16());
  EXPECT_EQ(*ResolvePrecision("auto"), Precision::kFloat32);
  const StatusOr<Precision> bf16 = ResolvePrecision("bf16");
  ASSERT_FALSE(bf16.ok());
  EXPECT_NE(bf16.status().message().find("capped below AVX512_BF16 (ONEDNN_MAX_CPU_ISA=AVX2"), std::string::npos)
      << bf16.status().message();
  EXPECT_EQ(FloatPart(Precision::kInt8), Precision::kFloat32);
  // Case as oneDNN takes it; a cap at or above AVX512_CORE_BF16, or a name oneDNN does not
  // know, caps nothing that matters here.
  IsaCapEnv::Set("ONEDNN_MAX_CPU_ISA", "avx512_core");
  EXPECT_TRUE(OneDnnCappedBelowBf16());
  for (const char* not_below : {"AVX512_CORE_BF16", "avx512_core_amx", "ALL", "bogus"}) {
    IsaCapEnv::Set("ONEDNN_MAX_CPU_ISA", not_below);
    EXPECT_FALSE(OneDnnCappedBelowBf16()) << not_below;
    EXPECT_EQ(CpuHasNativeBf16(), native) << not_below;
  }
  // oneDNN's older name counts too; ATen's alone is reported alone.
  unsetenv("ONEDNN_MAX_CPU_ISA");
  IsaCapEnv::Set("DNNL_MAX_CPU_ISA", "SSE41");
  EXPECT_TRUE(OneDnnCappedBelowBf16());
  unsetenv("DNNL_MAX_CPU_ISA");
  EXPECT_EQ(KernelIsaCap(), "ATEN_CPU_CAPABILITY=avx2");
  EXPECT_FALSE(OneDnnCappedBelowBf16());
  EXPECT_EQ(CpuHasNativeBf16(), native);
}

}  // namespace
}  // namespace v2v
