// The arithmetic the single-vehicle network's dense convolutions run at in inference (the
// backbone after its sparse first layer, and the output network — also V2VNet's). Torch-free.
//
// bf16: bfloat16 inputs and weights, float32 accumulation inside oneDNN, each BatchNorm folded
// into its conv, outputs back to float32 with the bias added in float32 (pnp_net.cc). ~1.7x
// faster convolutions where the CPU multiplies bfloat16 natively (AVX512_BF16); elsewhere
// oneDNN would emulate it, slower than float32, so "auto" picks it only there. Training,
// autograd, V2VNet's aggregation and the feature codec always run float32 (the codec's decode
// must be bit-exact across processes).
#pragma once

#include <string>

#include "core/status.h"

namespace v2v::perception {

enum class Precision { kFloat32, kBFloat16 };

// "fp32" / "bf16".
const char* PrecisionName(Precision p);
// Whether this CPU multiplies bfloat16 natively (AVX512_BF16).
bool CpuHasNativeBf16();
// "fp32", "bf16" or "auto" (bf16 where CpuHasNativeBf16, else fp32). bf16 on a CPU without
// native bfloat16 is an error: it would be slower than fp32, the opposite of why one asks.
StatusOr<Precision> ResolvePrecision(const std::string& name);

}  // namespace v2v::perception
