// The arithmetic the networks' dense convolutions run at in inference: the single-vehicle
// network's (the backbone after its sparse first layer, and the output network — also
// V2VNet's) and the feature codec's synthesis transform. Torch-free.
//
// bf16: bfloat16 inputs and weights, float32 accumulation inside oneDNN, each BatchNorm folded
// into its conv, outputs back to float32 with the bias added in float32 (tensor/onednn_conv.h).
// ~1.7x faster convolutions where the CPU multiplies bfloat16 natively (AVX512_BF16);
// elsewhere oneDNN would emulate it, slower than float32, so "auto" picks it only there.
// Always float32: training and autograd, V2VNet's aggregation (convs too small for bf16's
// conversions to pay: its GRU's 144 -> 160 1 x 1 gains 0.3 ms, the rest lose), and
// everything of the codec that decides bits — its analysis transforms and the scale indexes
// (hyper_synthesis.h), which sender and receiver must compute alike.
#pragma once

#include <string>

#include "core/status.h"

namespace v2v {

// int8: the output networks' blocks at int8 with activation ranges calibrated on val
// (perception/int8_head.h; a network without a calibration file stays float), every other
// dense conv at FloatPart(kInt8).
enum class Precision { kFloat32, kBFloat16, kInt8 };

// "fp32" / "bf16" / "int8".
const char* PrecisionName(Precision p);
// What the convs that are not int8 run at: p itself, or for int8 bf16 where the CPU has it
// natively, else fp32.
Precision FloatPart(Precision p);
// Whether this CPU multiplies bfloat16 natively (AVX512_BF16) and oneDNN may use it (not
// capped below it by ONEDNN_MAX_CPU_ISA: host_cpu.h).
bool CpuHasNativeBf16();
// "fp32", "bf16", "int8" or "auto" (bf16 where CpuHasNativeBf16, else fp32). bf16 on a CPU
// without native bfloat16 is an error: it would be slower than fp32, the opposite of why one
// asks.
StatusOr<Precision> ResolvePrecision(const std::string& name);

}  // namespace v2v
