// The learned feature codec (Ballé 2018 scale hyperprior, compression/learned/hyperprior_net.h)
// behind the FeatureCodec interface, loaded from a model file written by `v2v train --stage
// codec`. Torch-free header.
//
// Bitstream (container codec kLearnedHyperprior): latents[0] = y's shape, latents[1] = w's
// shape; section 0 = rANS stream of round(w), coded per channel with the model's factorised
// tables; section 1 = rANS stream of round(y), each element coded with the Gaussian table
// its scale index selects. The indexes come from the deterministic hyper-synthesis
// (hyper_synthesis.h), so they match bit for bit on both sides.
//
// Model file (torch archive): the network's parameters, "codec.config" (int64: z, y, w
// channels and the four hidden widths), and the frozen integer CDF tables ("codec.w_cdf",
// "codec.y_cdf": flattened, with lengths and offsets), so a model file fully defines its
// bitstream. Loading validates every table.
#pragma once

#include <memory>
#include <string>

#include "compression/feature_codec.h"
#include "core/inference_precision.h"

namespace v2v::compression {

// Decoded latent values beyond this magnitude are rejected (a real latent never comes close).
inline constexpr int32_t kMaxLatentMagnitude = 1 << 14;

struct LearnedCodecShape {
  int z_channels = 0, y_channels = 0, w_channels = 0;
};

class LearnedCodec : public FeatureCodec {
 public:
  virtual LearnedCodecShape shape() const = 0;
  // Bits the rANS streams would take under an ideal coder (for the entropy-bound report).
  virtual StatusOr<double> IdealBits(const FeatureMap& map) const = 0;
  // The decoder's synthesis transform's arithmetic (core/inference_precision.h): what Decode
  // returns moves by bfloat16 rounding; the bitstream, Encode and the decoded symbols do not.
  virtual void SetSynthesisPrecision(Precision p) = 0;
};

StatusOr<std::unique_ptr<LearnedCodec>> LoadLearnedCodec(const std::string& model_path);

// Threads libtorch may use in this process (g_a, h_a, g_s); the coded symbols and scale
// indexes do not depend on it.
void SetTorchThreads(int threads);

}  // namespace v2v::compression
