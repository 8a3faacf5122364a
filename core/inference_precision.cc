#include "core/inference_precision.h"

#include "core/host_cpu.h"

namespace v2v {

const char* PrecisionName(Precision p) {
  switch (p) {
    case Precision::kFloat32: return "fp32";
    case Precision::kBFloat16: return "bf16";
    case Precision::kInt8: return "int8";
  }
  return "fp32";
}

Precision FloatPart(Precision p) {
  if (p != Precision::kInt8) return p;
  return CpuHasNativeBf16() ? Precision::kBFloat16 : Precision::kFloat32;
}

bool CpuHasNativeBf16() {
#if defined(__GNUC__) && defined(__x86_64__)
  // oneDNN capped below AVX512_CORE_BF16 (host_cpu.h) emulates bfloat16 even here.
  return __builtin_cpu_supports("avx512bf16") && !OneDnnCappedBelowBf16();
#else
  return false;
#endif
}

StatusOr<Precision> ResolvePrecision(const std::string& name) {
  if (name == "fp32") return Precision::kFloat32;
  if (name == "int8") return Precision::kInt8;
  if (name == "auto") return CpuHasNativeBf16() ? Precision::kBFloat16 : Precision::kFloat32;
  if (name == "bf16") {
    if (!CpuHasNativeBf16()) {
      if (OneDnnCappedBelowBf16())
        return InvalidArgumentError("precision bf16: oneDNN is capped below AVX512_BF16 (" + KernelIsaCap() +
                                    "), so bfloat16 would be emulated; use fp32 or auto");
      return InvalidArgumentError("precision bf16: this CPU has no native bfloat16 (AVX512_BF16); use fp32 or auto");
    }
    return Precision::kBFloat16;
  }
  return InvalidArgumentError("precision must be fp32, bf16, int8 or auto, got \"" + name + "\"");
}

}  // namespace v2v
