// tensor/: libtorch helpers shared by every module that runs a network (perception,
// aggregation, compression/learned); header-only, for torch translation units only.
//
// Conv2d forward through oneDNN whatever the kernel size and thread count.
//
// Why: this libtorch (Debian 1.13, reference BLAS) sends a 1 x 1 conv on a batch < 16 with
// one thread to im2col + the reference BLAS — 2-3x slower than oneDNN at 64-160 channels on
// 100 x 40 — and with more threads to oneDNN, so its result also depended on the thread
// count. Calling oneDNN directly is faster and thread-count independent (measured: 1 vs 2
// threads bit-identical). Parameters stay the module's (files are plain Conv2d weights).
#pragma once

#include <ATen/ops/mkldnn_convolution.h>
#include <torch/torch.h>

#include <array>
#include <mutex>
#include <utility>

#include "core/inference_precision.h"

namespace v2v::tensor {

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

// A conv's weights and bias (zeros without one) with the BatchNorm after it, if any, folded
// in: the float32 tensors the reduced-precision paths start from (inference; detached).
inline std::pair<torch::Tensor, torch::Tensor> FoldedConvBn(const torch::nn::Conv2dImpl& c, const torch::nn::BatchNorm2dImpl* bn) {
  torch::NoGradGuard ng;
  const int64_t out = c.weight.size(0);
  torch::Tensor w = c.weight.detach(), b = c.bias.defined() ? c.bias.detach() : torch::zeros({out}, w.options());
  if (bn) {
    const torch::Tensor scale = bn->weight.detach() / torch::sqrt(bn->running_var + bn->options.eps());
    w = w * scale.view({-1, 1, 1, 1});
    b = (b - bn->running_mean) * scale + bn->bias.detach();
  }
  return {w, b};
}

// A conv (and the BatchNorm after it, folded in) run at bfloat16 for inference
// (inference_precision.h): weights converted once and rebuilt when a source tensor changes —
// a load or an optimizer step moves its version counter. The bias is added in float32 after
// the conversion back, so only the products are rounded. Thread-safe.
class Bf16Conv {
 public:
  // Whether `owner` runs `c` at bfloat16 on `x`: asked for, inference (eval mode, no autograd),
  // a float32 input and numeric padding (a string padding such as "same" stays on the module's
  // own float32 forward).
  static bool Runs(Precision wanted, const torch::nn::Module& owner, const torch::nn::Conv2dImpl& c, const torch::Tensor& x) {
    return wanted == Precision::kBFloat16 && !owner.is_training() && !torch::GradMode::is_enabled() &&
           x.scalar_type() == torch::kFloat32 && c10::get_if<torch::ExpandingArray<2>>(&c.options.padding()) != nullptr;
  }

  // Callers check Runs() first.
  torch::Tensor operator()(const torch::nn::Conv2dImpl& c, const torch::nn::BatchNorm2dImpl* bn, const torch::Tensor& x) {
    torch::Tensor w, b;
    {
      std::lock_guard<std::mutex> lock(mu_);
      Refresh(c, bn);
      w = weight_;
      b = bias_;
    }
    const auto& o = c.options;
    const auto* pad = c10::get_if<torch::ExpandingArray<2>>(&o.padding());
    TORCH_CHECK(pad != nullptr, "Bf16Conv: string padding is not supported (check Bf16Conv::Runs first)");
    const torch::Tensor y = at::mkldnn_convolution(x.to(torch::kBFloat16), w, c10::nullopt, **pad, *o.stride(), *o.dilation(), o.groups());
    return y.to(torch::kFloat32).add_(b);
  }

 private:
  void Refresh(const torch::nn::Conv2dImpl& c, const torch::nn::BatchNorm2dImpl* bn) {
    Key key{};  // a fixed array: no allocation per call
    size_t n = 0;
    auto add = [&](const torch::Tensor& t) { key[n++] = {t.defined() ? t.data_ptr() : nullptr, t.defined() ? t._version() : 0}; };
    add(c.weight);
    add(c.bias);
    if (bn) {
      add(bn->weight);
      add(bn->bias);
      add(bn->running_mean);
      add(bn->running_var);
    }
    if (key == key_) return;
    torch::NoGradGuard ng;
    const auto [w, b] = FoldedConvBn(c, bn);
    weight_ = w.to(torch::kBFloat16).contiguous();
    bias_ = b.to(torch::kFloat32).view({1, c.weight.size(0), 1, 1}).contiguous();
    key_ = key;
  }

  // (storage, version counter) of weight, bias and the BatchNorm's four tensors.
  using Key = std::array<std::pair<const void*, uint32_t>, 6>;
  std::mutex mu_;
  Key key_{};
  torch::Tensor weight_, bias_;
};

}  // namespace v2v::tensor
