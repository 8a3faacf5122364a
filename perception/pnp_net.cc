#include "perception/pnp_net.h"

#include "perception/onednn_conv.h"

namespace v2v::perception {

namespace nn = torch::nn;

ConvBnReluImpl::ConvBnReluImpl(int in, int out, int stride, int dilation) {
  conv = register_module("conv", nn::Conv2d(nn::Conv2dOptions(in, out, 3).stride(stride).padding(dilation).dilation(dilation).bias(false)));
  bn = register_module("bn", nn::BatchNorm2d(out));
}
torch::Tensor ConvBnReluImpl::forward(const torch::Tensor& x) { return torch::relu(bn->forward(OneDnnConv(*conv, x))); }

LidarBackboneImpl::LidarBackboneImpl(const NetConfig& c) {
  c1 = register_module("c1", ConvBnRelu(c.in_channels, 32, 2));
  c2 = register_module("c2", ConvBnRelu(32, c.z_channels, 1));
  c3 = register_module("c3", ConvBnRelu(c.z_channels, c.z_channels, 2));
}
torch::Tensor LidarBackboneImpl::forward(const torch::Tensor& x) { return c3->forward(c2->forward(c1->forward(x))); }

InceptionBlockImpl::InceptionBlockImpl(int ch) {
  const int b = ch / 2;
  b1 = register_module("b1", ConvBnRelu(ch, b, 1, 1));
  b3 = register_module("b3", ConvBnRelu(ch, b, 1, 2));
  b5 = register_module("b5", ConvBnRelu(ch, b, 1, 4));
  project = register_module("project", nn::Conv2d(nn::Conv2dOptions(3 * b, ch, 1)));
}
torch::Tensor InceptionBlockImpl::forward(const torch::Tensor& x) {
  return torch::relu(x + OneDnnConv(*project, torch::cat({b1->forward(x), b3->forward(x), b5->forward(x)}, 1)));
}

OutputNetworkImpl::OutputNetworkImpl(const NetConfig& c) {
  blocks = register_module("blocks", nn::Sequential(InceptionBlock(c.z_channels), InceptionBlock(c.z_channels),
                                                    InceptionBlock(c.z_channels), InceptionBlock(c.z_channels)));
  det = register_module("det", nn::Conv2d(nn::Conv2dOptions(c.z_channels, 1 + kBoxValues, 1)));
  fcst = register_module("fcst", nn::Conv2d(nn::Conv2dOptions(c.z_channels, kForecastValues, 1)));
  // Start with a low score everywhere (focal-loss prior 0.01), so training is stable.
  torch::NoGradGuard g;
  det->bias[0].fill_(-4.6);
}
HeadOutput OutputNetworkImpl::forward(const torch::Tensor& z) {
  const torch::Tensor f = blocks->forward(z);
  const torch::Tensor d = OneDnnConv(*det, f);
  return {d.narrow(1, 0, 1), d.narrow(1, 1, kBoxValues), OneDnnConv(*fcst, f)};
}

PnpNetImpl::PnpNetImpl(const NetConfig& c) {
  backbone = register_module("backbone", LidarBackbone(c));
  head = register_module("head", OutputNetwork(c));
}

LossTerms PnpLoss(const HeadOutput& out, const torch::Tensor& cls, const torch::Tensor& box, const torch::Tensor& fcst) {
  const torch::Tensor p = torch::sigmoid(out.score_logits);
  const torch::Tensor ce = torch::binary_cross_entropy_with_logits(out.score_logits, cls, {}, {}, at::Reduction::None);
  const torch::Tensor pt = cls * p + (1 - cls) * (1 - p);
  const torch::Tensor alpha = cls * 0.25 + (1 - cls) * 0.75;
  const torch::Tensor npos = torch::clamp_min(cls.sum(), 1.0);
  LossTerms l;
  l.cls = (alpha * torch::pow(1 - pt, 2.0) * ce).sum() / npos;
  const torch::Tensor mask = cls;  // N x 1 x h x w, broadcast over value planes
  l.box = (torch::smooth_l1_loss(out.box, box, at::Reduction::None) * mask).sum() / npos;
  l.forecast = (torch::smooth_l1_loss(out.forecast, fcst, at::Reduction::None) * mask).sum() / npos;
  l.total = l.cls + l.box + l.forecast;
  return l;
}

std::vector<ScoredDetection> DetectOnZ(const BevGrid& grid, OutputNetwork& head, const torch::Tensor& z) {
  const HeadOutput out = head->forward(z);
  const torch::Tensor score = torch::sigmoid(out.score_logits).contiguous();
  const torch::Tensor box = out.box.contiguous(), fc = out.forecast.contiguous();
  return Decode(grid, score.data_ptr<float>(), box.data_ptr<float>(), fc.data_ptr<float>());
}

}  // namespace v2v::perception
