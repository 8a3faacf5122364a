// The learned feature codec's network (libtorch): Ballé et al. 2018 scale hyperprior,
// adapted to the backbone's BEV feature map z (C x H x W, non-negative). Include only from
// .cc files: torch headers are expensive.
//
//   z --g_a: conv3x3/2, simplified GDN, conv3x3--> y (Cy x H/2 x W/2)        latent, coded
//   |y| --h_a: conv3x3, ReLU, conv3x3/2--> w (Cw x H/4 x W/4)                 hyper-latent, coded
//   round(w) --h_s: conv3x3, PixelShuffle(2), ReLU, conv3x3--> log sigma      per-element scale
//   round(y) --g_s: conv3x3, PixelShuffle(2), inverse GDN, conv3x3, ReLU--> z_hat
//
// With config.context (issue 28's "better context"): a checkerboard context (He et al.,
// CVPR 2021). y's cells split like a chessboard; the anchors ((row + col) even) are coded
// as above, then c_x (conv3x3 of the decoded anchors, zero elsewhere) gives every other
// cell a mean and an offset to h_s's log sigma: those cells code round(y - mean) and decode
// as that plus the mean. The decoder has the anchors before it needs the rest.
//
// Rate: w under a factorised, per-channel learned density (the "entropy bottleneck");
// y under a zero-mean Gaussian with scale sigma, convolved with a unit uniform. Training
// quantises with additive uniform noise for the rate and straight-through rounding for the
// reconstruction; at run time both are rounded. No ConvTranspose2d (slow here).
#pragma once

#include <torch/torch.h>

#include "compression/learned/scale_table.h"
#include "core/inference_precision.h"
#include "tensor/onednn_conv.h"

namespace v2v::compression {

struct HyperpriorConfig {
  int z_channels = 64;
  int y_channels = 32;
  int w_channels = 16;
  int analysis_hidden = 96;   // g_a's middle width
  int hyper_hidden = 48;      // h_a's middle width
  int hyper_synth_hidden = 24;  // h_s's width after the pixel shuffle
  int synth_hidden = 32;      // g_s's width after the pixel shuffle
  int context = 0;            // 1: the checkerboard context c_x (y -> 2 y channels: mean, log-scale offset)
};

// 1 on y's anchor cells ((row + col) even), 0 elsewhere.
inline bool IsAnchorCell(int64_t row, int64_t col) { return ((row + col) & 1) == 0; }


// Simplified GDN (Johnston et al. 2019): y = x / (beta + gamma * |x|), inverse y = x * (...).
struct SimplifiedGdnImpl : torch::nn::Module {
  SimplifiedGdnImpl(int channels, bool inverse);
  torch::Tensor forward(const torch::Tensor& x);
  torch::Tensor beta, gamma;
  bool inverse;
};
TORCH_MODULE(SimplifiedGdn);

// Per-channel learned cumulative density (Ballé 2018, appendix 6.1), filters (3, 3, 3).
struct FactorizedDensityImpl : torch::nn::Module {
  explicit FactorizedDensityImpl(int channels);
  // Logits of the CDF at x (N x C x H x W), element-wise per channel.
  torch::Tensor LogitsCumulative(const torch::Tensor& x);
  // P(value in [x - 0.5, x + 0.5]), bounded below.
  torch::Tensor Likelihood(const torch::Tensor& x);
  int channels;
  std::vector<torch::Tensor> matrices, biases, factors;
};
TORCH_MODULE(FactorizedDensity);

struct HyperpriorNetImpl : torch::nn::Module {
  explicit HyperpriorNetImpl(const HyperpriorConfig& c);
  torch::Tensor Analysis(const torch::Tensor& z);
  torch::Tensor HyperAnalysis(const torch::Tensor& y);
  torch::Tensor HyperSynthesisLogScale(const torch::Tensor& w_hat);
  // The context's mean and log-scale offset (each N x Cy x H x W, zero on the anchors) from
  // y_hat on the anchors (anything elsewhere is masked off).
  std::pair<torch::Tensor, torch::Tensor> ContextMeanOffset(const torch::Tensor& y_hat);
  // g_s. In inference (eval mode, no autograd) at `synthesis_precision` (core/inference_precision.h).
  torch::Tensor Synthesis(const torch::Tensor& y_hat);
  // g_s's output on z cells [r0, r0 + rows) x [c0, c0 + cols) only (N x C x rows x cols), from
  // the y cells they depend on (each 3 x 3 conv's halo, through the 2x pixel shuffle): the
  // same values as Synthesis's there, up to float rounding. The window must be inside the map.
  torch::Tensor SynthesisWindow(const torch::Tensor& y_hat, int64_t r0, int64_t rows, int64_t c0, int64_t cols);

  struct Output {
    torch::Tensor z_hat;
    torch::Tensor bits_y, bits_w;  // per sample (N)
  };
  // The training-time forward pass (noise for the rate, straight-through rounding for z_hat).
  // budget_bytes > 0 trains for the sparse form (learned_codec.h): per sample, only the y
  // cells costing the most bits that fit the budget (after w, the container and the mask)
  // are kept — the rest are zero in z_hat's input and cost no rate — as the encoder does.
  Output forward(const torch::Tensor& z, bool training, double budget_bytes = 0);

  HyperpriorConfig config;
  torch::nn::Conv2d ga1{nullptr}, ga2{nullptr}, ha1{nullptr}, ha2{nullptr}, hs1{nullptr}, hs2{nullptr}, gs1{nullptr},
      gs2{nullptr}, cx{nullptr};  // cx: only with config.context, zero at initialisation (no context yet)
  SimplifiedGdn gdn{nullptr}, igdn{nullptr};
  FactorizedDensity density{nullptr};
  // The decoder's z_hat feeds the receiver's own fusion only: the coded symbols and scale
  // indexes never depend on it, so it may run at bf16 where the CPU has it.
  Precision synthesis_precision = Precision::kFloat32;
  tensor::Bf16Conv gs1_bf16, gs2_bf16;
};
TORCH_MODULE(HyperpriorNet);

// N x 1 x h x w: 1 on the anchor cells.
torch::Tensor AnchorMask(int64_t h, int64_t w, const torch::TensorOptions& options);

// The y cells the sparse form keeps under `budget_bits` for y (N): 1 for each cell of the
// largest prefix, in descending order of cell_bits (N x H x W), whose bits fit; N x 1 x H x W.
torch::Tensor KeptCells(const torch::Tensor& cell_bits, const torch::Tensor& budget_bits);

// Gaussian-conditional likelihood of integer-offset values x under N(0, sigma) * U(-0.5, 0.5).
torch::Tensor GaussianLikelihood(const torch::Tensor& x, const torch::Tensor& sigma);

// The kScaleLevels scales, log-spaced on [kScaleMin, kScaleMax]; an element uses the
// smallest scale not below its sigma (ScaleIndexOf in hyper_synthesis.h).
std::vector<double> ScaleTable();

}  // namespace v2v::compression
