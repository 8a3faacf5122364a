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
// With a byte budget (SetByteBudget, issue 28: one ITS-G5 packet) Encode writes the sparse
// form instead (container codec kLearnedSparse): the same w, then only the latent cells (one
// cell of y = 2 x 2 cells of z, all y channels) that carry the most bits, as many as keep the
// whole message within the budget. Section 0 = w as above; section 1 = the cell mask: uint16
// budget (the rate target the sender used), uint16 kept cells, then an rANS stream of one
// binary symbol per cell (raster order) under a table made from the kept count (integer
// arithmetic, so both sides build the same); section 2 = round(y) of the kept cells only,
// channel-major, raster order within a channel. A cell not sent decodes as y = 0, the
// prior's mode (what the synthesis would be given with no information). Decode reads both
// forms whatever the budget.
//
// A model with the checkerboard context (hyperprior_net.h, HyperpriorConfig::context) writes
// y as two streams instead of one, in both forms: the anchor cells' symbols (under h_s's
// indexes), then the other cells' residuals round(y - mean) under the indexes the context
// gives from the decoded anchors; so the dense form has 3 sections and the sparse form 4. In
// the sparse form the context sees only the anchors sent, and a non-anchor cell not sent
// decodes as its mean. A receiver whose model differs in this respect refuses the message
// (section count). The mean and indexes come from hyper_synthesis.h's deterministic
// convolution, so both sides agree bit for bit.
//
// Model file (torch archive): the network's parameters, "codec.config" (int64: z, y, w
// channels, the four hidden widths, and with the context an eighth field, 1), and the frozen integer CDF tables ("codec.w_cdf",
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
  bool context = false;  // the checkerboard context (below)
};

class LearnedCodec : public FeatureCodec {
 public:
  virtual LearnedCodecShape shape() const = 0;
  // Bits the rANS streams would take under an ideal coder (for the entropy-bound report).
  virtual StatusOr<double> IdealBits(const FeatureMap& map) const = 0;
  // The decoder's synthesis transform's arithmetic (core/inference_precision.h): what Decode
  // returns moves by bfloat16 rounding; the bitstream, Encode and the decoded symbols do not.
  virtual void SetSynthesisPrecision(Precision p) = 0;
  // 0 (the default): Encode writes the dense form. Otherwise the sparse form, at most `bytes`
  // long unless w alone does not fit (then w and no cell: the shortest message there is).
  // Set before the codec is shared; id() then says kLearnedSparse.
  virtual void SetByteBudget(size_t bytes) = 0;
  virtual size_t byte_budget() const = 0;
  // The sparse form with the cells ranked first by `cell_priority` (one value per latent
  // cell, raster order: (z.h / 2) x (z.w / 2); higher goes first), then by their bits as
  // Encode ranks them: a sender that knows which cells matter (its own detection scores,
  // Where2comm) sends those before the ones the prior merely failed to predict. The same
  // bitstream form, so any receiver decodes it. Needs a budget; kInvalidArgument for a
  // priority of the wrong size or not finite.
  virtual StatusOr<std::vector<uint8_t>> EncodeRanked(const FeatureMap& map, const std::vector<float>& cell_priority) const = 0;
};

// The sparse form's budget field is 16 bits.
inline constexpr size_t kMaxLearnedByteBudget = 65535;
// The sparse form's mask section starts with these: uint16 budget, uint16 kept cells.
inline constexpr size_t kMaskHeaderBytes = 4;

StatusOr<std::unique_ptr<LearnedCodec>> LoadLearnedCodec(const std::string& model_path);

// Threads libtorch may use in this process (g_a, h_a, g_s); the coded symbols and scale
// indexes do not depend on it.
void SetTorchThreads(int threads);

}  // namespace v2v::compression
