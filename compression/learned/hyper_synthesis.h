// The hyper-synthesis h_s evaluated in plain, single-threaded C++ with a fixed summation
// order, so sender and receiver compute bit-identical scale indexes from the decoded
// hyper-latent whatever their thread counts or BLAS. A receiver whose indexes differ by one
// from the sender's decodes garbage without noticing (CompressAI issues #279, #309); torch's
// convolutions do not promise that. Only h_s needs this: g_a/h_a run on the sender alone and
// g_s consumes symbols that are already decoded.
//
// This file is compiled with -ffp-contract=off (no fused multiply-add contraction), so the
// result is the same on every x86-64 build of this code.
#pragma once

#include <cstdint>
#include <vector>

#include "core/status.h"

namespace v2v::compression {

struct Conv3x3Weights {
  int in = 0, out = 0;
  std::vector<float> weight;  // out x in x 3 x 3 (torch layout)
  std::vector<float> bias;    // out
};

// kInvalidArgument unless `c` is a finite in -> out 3x3 convolution.
Status ValidateConv3x3(const Conv3x3Weights& c, int in, int out, const char* name);

// The same-padded, stride-1 3x3 convolution of `in` (c.in x h x w) in the fixed order below
// (c.out x h x w): what h_s and the checkerboard context (learned_codec.h) run on both sides.
std::vector<float> DeterministicConv3x3(const Conv3x3Weights& c, const std::vector<float>& in, int h, int w);

struct HyperSynthesisWeights {
  Conv3x3Weights hs1;  // w_channels -> 4 * hidden, then PixelShuffle(2), ReLU
  Conv3x3Weights hs2;  // hidden -> y_channels: log sigma
  Status Validate(int w_channels, int y_channels) const;
};

// log sigma of every element of y (y_channels x 2h x 2w): h_s(w_hat), fixed order.
std::vector<float> HyperSynthesisLogScale(const HyperSynthesisWeights& weights, const std::vector<int32_t>& w_hat, int h,
                                          int w);

// Scale-table index of every element of y (y_channels x 2h x 2w) from the integer
// hyper-latent w_hat (w_channels x h x w): log sigma = h_s(w_hat), index = the smallest scale
// of the table (compression/learned/hyperprior_net.h) not below sigma. Non-finite values
// (absurd decoded latents) map to the largest scale.
std::vector<int32_t> ScaleIndexes(const HyperSynthesisWeights& weights, const std::vector<int32_t>& w_hat, int w_channels,
                                  int h, int w);

// Index of log sigma in the table of `levels` scales log-spaced on [min_scale, max_scale].
int32_t ScaleIndexOf(float log_sigma, double min_scale, double max_scale, int levels);

}  // namespace v2v::compression
