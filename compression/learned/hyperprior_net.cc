#include "compression/learned/hyperprior_net.h"

#include <cmath>
#include <tuple>

#include "compression/bitstream_container.h"
#include "compression/learned/learned_codec.h"

namespace v2v::compression {

namespace nn = torch::nn;

namespace {
nn::Conv2d Conv3(int in, int out, int stride = 1) {
  return nn::Conv2d(nn::Conv2dOptions(in, out, 3).stride(stride).padding(1));
}
constexpr double kLikelihoodFloor = 1e-9;
}  // namespace

SimplifiedGdnImpl::SimplifiedGdnImpl(int channels, bool inv) : inverse(inv) {
  beta = register_parameter("beta", torch::ones({channels}));
  gamma = register_parameter("gamma", 0.1 * torch::eye(channels));
}

torch::Tensor SimplifiedGdnImpl::forward(const torch::Tensor& x) {
  // Non-negative parameters by reparametrisation (absolute value), beta bounded away from 0.
  // The channel mix as a batched matmul, not a 1x1 conv2d: this libtorch's 1x1 convolution
  // gives thread-count-dependent results, and the decoder's z_hat must not.
  const int64_t n = x.size(0), c = beta.size(0);
  if (!is_training() && !torch::GradMode::is_enabled() && x.scalar_type() == torch::kFloat32) {
    // Inference: the mix as a 1 x 1 conv through oneDNN called directly, which is thread-count
    // independent too (tensor/onednn_conv.h) and ~3.5x the matmul on this libtorch's reference
    // BLAS (32 channels at 100 x 40: 0.10 vs 0.37 ms); the same function up to float rounding.
    const torch::Tensor norm = tensor::OneDnnConv1x1(torch::abs(x), torch::abs(gamma).view({c, c, 1, 1}), torch::abs(beta) + 1e-3);
    return inverse ? x * norm : x / norm;
  }
  const torch::Tensor mixed = torch::matmul(torch::abs(gamma), torch::abs(x).reshape({n, c, -1}));
  const torch::Tensor norm = mixed.view_as(x) + (torch::abs(beta) + 1e-3).view({1, c, 1, 1});
  return inverse ? x * norm : x / norm;
}

FactorizedDensityImpl::FactorizedDensityImpl(int c) : channels(c) {
  const std::vector<int> dims = {1, 3, 3, 3, 1};
  const double init_scale = 10.0;
  const double scale = std::pow(init_scale, 1.0 / (dims.size() - 1));
  for (size_t k = 0; k + 1 < dims.size(); ++k) {
    const double init = std::log(std::expm1(1.0 / scale / dims[k + 1]));
    matrices.push_back(register_parameter("matrix" + std::to_string(k), torch::full({c, dims[k + 1], dims[k]}, init)));
    biases.push_back(register_parameter("bias" + std::to_string(k), torch::rand({c, dims[k + 1], 1}) - 0.5));
    if (k + 2 < dims.size())
      factors.push_back(register_parameter("factor" + std::to_string(k), torch::zeros({c, dims[k + 1], 1})));
  }
}

torch::Tensor FactorizedDensityImpl::LogitsCumulative(const torch::Tensor& x) {
  // N x C x H x W -> C x 1 x (N H W), one small MLP per channel via batched matmul.
  const auto sizes = x.sizes().vec();
  torch::Tensor v = x.transpose(0, 1).reshape({channels, 1, -1});
  for (size_t k = 0; k < matrices.size(); ++k) {
    v = torch::matmul(torch::softplus(matrices[k]), v) + biases[k];
    if (k < factors.size()) v = v + torch::tanh(factors[k]) * torch::tanh(v);
  }
  return v.reshape({channels, sizes[0], sizes[2], sizes[3]}).transpose(0, 1);
}

torch::Tensor FactorizedDensityImpl::Likelihood(const torch::Tensor& x) {
  const torch::Tensor lower = LogitsCumulative(x - 0.5);
  const torch::Tensor upper = LogitsCumulative(x + 0.5);
  // Evaluate in the tail where the sigmoid is accurate (Ballé's sign trick).
  const torch::Tensor sign = -torch::sign(lower + upper).detach();
  return torch::clamp_min(torch::abs(torch::sigmoid(sign * upper) - torch::sigmoid(sign * lower)), kLikelihoodFloor);
}

torch::Tensor GaussianLikelihood(const torch::Tensor& x, const torch::Tensor& sigma) {
  const torch::Tensor v = torch::abs(x);
  const double k = 1.0 / std::sqrt(2.0);
  const torch::Tensor upper = 0.5 * torch::erfc(-(0.5 - v) / sigma * k);
  const torch::Tensor lower = 0.5 * torch::erfc(-(-0.5 - v) / sigma * k);
  return torch::clamp_min(upper - lower, kLikelihoodFloor);
}

std::vector<double> ScaleTable() {
  std::vector<double> t(kScaleLevels);
  const double a = std::log(kScaleMin), b = std::log(kScaleMax);
  for (int i = 0; i < kScaleLevels; ++i) t[i] = std::exp(a + (b - a) * i / (kScaleLevels - 1));
  return t;
}

HyperpriorNetImpl::HyperpriorNetImpl(const HyperpriorConfig& c) : config(c) {
  ga1 = register_module("ga1", Conv3(c.z_channels, c.analysis_hidden, 2));
  gdn = register_module("gdn", SimplifiedGdn(c.analysis_hidden, false));
  ga2 = register_module("ga2", Conv3(c.analysis_hidden, c.y_channels));
  ha1 = register_module("ha1", Conv3(c.y_channels, c.hyper_hidden));
  ha2 = register_module("ha2", Conv3(c.hyper_hidden, c.w_channels, 2));
  hs1 = register_module("hs1", Conv3(c.w_channels, 4 * c.hyper_synth_hidden));
  hs2 = register_module("hs2", Conv3(c.hyper_synth_hidden, c.y_channels));
  gs1 = register_module("gs1", Conv3(c.y_channels, 4 * c.synth_hidden));
  igdn = register_module("igdn", SimplifiedGdn(c.synth_hidden, true));
  gs2 = register_module("gs2", Conv3(c.synth_hidden, c.z_channels));
  density = register_module("density", FactorizedDensity(c.w_channels));
  if (c.context) {
    cx = register_module("cx", Conv3(c.y_channels, 2 * c.y_channels));
    torch::NoGradGuard g;
    cx->weight.zero_();
    cx->bias.zero_();
  }
}

torch::Tensor AnchorMask(int64_t h, int64_t w, const torch::TensorOptions& options) {
  const torch::Tensor r = torch::arange(h, options).view({h, 1}), c = torch::arange(w, options).view({1, w});
  return (1 - torch::remainder(r + c, 2)).view({1, 1, h, w});
}

std::pair<torch::Tensor, torch::Tensor> HyperpriorNetImpl::ContextMeanOffset(const torch::Tensor& y_hat) {
  const torch::Tensor anchors = AnchorMask(y_hat.size(2), y_hat.size(3), y_hat.options());
  const torch::Tensor out = cx->forward(y_hat * anchors) * (1 - anchors);
  const int64_t c = config.y_channels;
  return {out.narrow(1, 0, c), out.narrow(1, c, c)};
}

torch::Tensor HyperpriorNetImpl::Analysis(const torch::Tensor& z) { return ga2->forward(gdn->forward(ga1->forward(z))); }

torch::Tensor HyperpriorNetImpl::HyperAnalysis(const torch::Tensor& y) {
  return ha2->forward(torch::relu(ha1->forward(torch::abs(y))));
}

torch::Tensor HyperpriorNetImpl::HyperSynthesisLogScale(const torch::Tensor& w_hat) {
  return hs2->forward(torch::relu(torch::pixel_shuffle(hs1->forward(w_hat), 2)));
}

torch::Tensor HyperpriorNetImpl::Synthesis(const torch::Tensor& y_hat) {
  return SynthesisWindow(y_hat, 0, 2 * y_hat.size(2), 0, 2 * y_hat.size(3));
}

namespace {
// Along one axis of y (ny cells, z has 2 ny), for z cells [a, b): gs1's input cells
// [y0, y1) (its output cells [ya, yb) + its 3 x 3 halo) and gs2's input cells [2 ya, 2 yb)
// (its output [a, b) + its halo, through the pixel shuffle). Convs pad with zeros, right at a
// map edge and wrong at a window edge inside the map: each layer keeps only the cells whose
// inputs it had.
struct SynthesisSpan {
  int64_t y0, y1, ya, yb;
};
SynthesisSpan SpanFor(int64_t a, int64_t b, int64_t ny) {
  const int64_t za = std::max<int64_t>(0, a - 1), zb = std::min(2 * ny, b + 1);
  const int64_t ya = za / 2, yb = (zb - 1) / 2 + 1;
  return {std::max<int64_t>(0, ya - 1), std::min(ny, yb + 1), ya, yb};
}
}  // namespace

torch::Tensor HyperpriorNetImpl::SynthesisWindow(const torch::Tensor& y_hat, int64_t r0, int64_t rows, int64_t c0,
                                                 int64_t cols) {
  const SynthesisSpan r = SpanFor(r0, r0 + rows, y_hat.size(2)), c = SpanFor(c0, c0 + cols, y_hat.size(3));
  const torch::Tensor y = y_hat.narrow(2, r.y0, r.y1 - r.y0).narrow(3, c.y0, c.y1 - c.y0);
  const bool bf16 = tensor::Bf16Conv::Runs(synthesis_precision, *this, *gs1, y_hat) &&
                    tensor::Bf16Conv::Runs(synthesis_precision, *this, *gs2, y_hat);
  torch::Tensor t = bf16 ? gs1_bf16(*gs1, nullptr, y) : gs1->forward(y);
  t = igdn->forward(torch::pixel_shuffle(t.narrow(2, r.ya - r.y0, r.yb - r.ya).narrow(3, c.ya - c.y0, c.yb - c.ya), 2));
  t = bf16 ? gs2_bf16(*gs2, nullptr, t).relu_() : torch::relu(gs2->forward(t));
  return t.narrow(2, r0 - 2 * r.ya, rows).narrow(3, c0 - 2 * c.ya, cols);
}

torch::Tensor KeptCells(const torch::Tensor& cell_bits, const torch::Tensor& budget_bits) {
  const torch::Tensor flat = cell_bits.detach().flatten(1);
  const auto sorted = flat.sort(1, /*descending=*/true);
  const torch::Tensor within = (std::get<0>(sorted).cumsum(1) <= budget_bits.detach().view({-1, 1})).to(flat.dtype());
  return torch::zeros_like(flat).scatter(1, std::get<1>(sorted), within).view_as(cell_bits).unsqueeze(1);
}

HyperpriorNetImpl::Output HyperpriorNetImpl::forward(const torch::Tensor& z, bool training, double budget_bytes) {
  const torch::Tensor y = Analysis(z);
  const torch::Tensor w = HyperAnalysis(y);
  const torch::Tensor w_q = training ? w + torch::rand_like(w) - 0.5 : torch::round(w);
  const torch::Tensor hyper_log_sigma = HyperSynthesisLogScale(w_q);
  const torch::Tensor y_st = y + (torch::round(y) - y).detach();
  const torch::Tensor noise = training ? torch::rand_like(y) - 0.5 : torch::Tensor();
  const double inv_ln2 = 1.0 / std::log(2.0);
  // Per-element bits and the decoded y (straight-through rounding), given the anchors the
  // context sees (`anchor_keep`: 1 where an anchor cell is sent; undefined: all).
  auto code = [&](const torch::Tensor& anchor_keep) {
    torch::Tensor mean = torch::zeros_like(y), offset = torch::zeros_like(y);
    if (config.context) std::tie(mean, offset) = ContextMeanOffset(anchor_keep.defined() ? y_st * anchor_keep : y_st);
    const torch::Tensor sigma = torch::exp(torch::clamp(hyper_log_sigma + offset, std::log(kScaleMin), std::log(kScaleMax)));
    const torch::Tensor residual = y - mean;
    const torch::Tensor residual_q = training ? residual + noise : torch::round(residual);
    const torch::Tensor bits = -torch::log(GaussianLikelihood(residual_q, sigma)) * inv_ln2;
    const torch::Tensor y_hat = mean + residual + (torch::round(residual) - residual).detach();
    return std::make_tuple(bits, y_hat, mean);
  };
  Output o;
  o.bits_w = -torch::log(density->Likelihood(w_q)).sum({1, 2, 3}) * inv_ln2;
  auto [y_bits, y_hat, mean] = code(torch::Tensor());
  if (budget_bytes <= 0) {
    o.bits_y = y_bits.sum({1, 2, 3});
    o.z_hat = Synthesis(y_hat);
    return o;
  }
  // What the encoder leaves for y: the budget less the container header, the mask section
  // (~1 bit a cell at most, its head and an rANS stream's 8-byte state) and w's stream (its
  // ideal bits and 8-byte state); with the context, y's second stream's state too.
  constexpr double kStreamStateBytes = 8;
  const double cells = static_cast<double>(y.size(2) * y.size(3));
  const double fixed = static_cast<double>(kContainerHeaderBytes + kMaskHeaderBytes) +
                       (config.context ? 3 : 2) * kStreamStateBytes + cells / 8;
  const torch::Tensor y_budget = torch::clamp_min((budget_bytes - fixed) * 8 - o.bits_w, 0);
  const torch::Tensor keep = KeptCells(y_bits.sum(1), y_budget);
  if (config.context) {
    // As the encoder does: the cells ranked with every anchor's context, then coded with the
    // kept anchors' only; a cell not sent decodes as its mean (zero on the anchors).
    std::tie(y_bits, y_hat, mean) = code(keep);
    o.bits_y = (y_bits * keep).sum({1, 2, 3});
    o.z_hat = Synthesis(y_hat * keep + mean * (1 - keep));
    return o;
  }
  o.bits_y = (y_bits * keep).sum({1, 2, 3});
  o.z_hat = Synthesis(y_st * keep);
  return o;
}

}  // namespace v2v::compression
