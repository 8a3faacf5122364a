// Conv2d forward through oneDNN whatever the kernel size and thread count. Include from
// torch .cc files only.
//
// Why: this libtorch (Debian 1.13, reference BLAS) sends a 1 x 1 conv on a batch < 16 with
// one thread to im2col + the reference BLAS — 2-3x slower than oneDNN at 64-160 channels on
// 100 x 40 — and with more threads to oneDNN, so its result also depended on the thread
// count. Calling oneDNN directly is faster and thread-count independent (measured: 1 vs 2
// threads bit-identical). Parameters stay the module's (files are plain Conv2d weights).
#pragma once

#include <ATen/ops/mkldnn_convolution.h>
#include <torch/torch.h>

namespace v2v::perception {

inline torch::Tensor OneDnnConv(const torch::nn::Conv2dImpl& c, const torch::Tensor& x) {
  const auto& o = c.options;
  const auto* pad = c10::get_if<torch::ExpandingArray<2>>(&o.padding());
  if (pad == nullptr || x.scalar_type() != torch::kFloat32) return const_cast<torch::nn::Conv2dImpl&>(c).forward(x);
  return at::mkldnn_convolution(x.contiguous(), c.weight, c.bias.defined() ? c10::optional<at::Tensor>(c.bias) : c10::nullopt,
                                *pad, *o.stride(), *o.dilation(), o.groups());
}

// A 1 x 1 conv with weights computed at run time (out x in x 1 x 1), e.g. mixed per call.
inline torch::Tensor OneDnnConv1x1(const torch::Tensor& x, const torch::Tensor& weight, const torch::Tensor& bias) {
  if (x.scalar_type() != torch::kFloat32) return torch::conv2d(x, weight, bias);
  return at::mkldnn_convolution(x.contiguous(), weight.contiguous(), bias.defined() ? c10::optional<at::Tensor>(bias) : c10::nullopt,
                                {0, 0}, {1, 1}, {1, 1}, 1);
}

}  // namespace v2v::perception
