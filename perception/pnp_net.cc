#include "perception/pnp_net.h"

#include <filesystem>

#include "core/model_paths.h"
#include "perception/grid_config.h"
#include "perception/sparse_conv.h"
#include "tensor/onednn_conv.h"

namespace v2v::perception {

namespace nn = torch::nn;

ConvBnReluImpl::ConvBnReluImpl(int in, int out, int stride, int dilation) {
  conv = register_module("conv", nn::Conv2d(nn::Conv2dOptions(in, out, 3).stride(stride).padding(dilation).dilation(dilation).bias(false)));
  bn = register_module("bn", nn::BatchNorm2d(out));
}
torch::Tensor ConvBnReluImpl::forward(const torch::Tensor& x) {
  if (tensor::Bf16Conv::Runs(precision, *this, *conv, x)) return bf16(*conv, bn.get(), x).relu_();
  return torch::relu(bn->forward(tensor::OneDnnConv(*conv, x)));
}

LidarBackboneImpl::LidarBackboneImpl(const NetConfig& c) {
  c1 = register_module("c1", ConvBnRelu(c.in_channels, 32, 2));
  c2 = register_module("c2", ConvBnRelu(32, c.z_channels, 1));
  c3 = register_module("c3", ConvBnRelu(c.z_channels, c.z_channels, 2));
}
namespace {

// c1's convolution from x's non-zeros; same result as the dense conv up to float summation order.
torch::Tensor SparseFirstConv(const nn::Conv2dImpl& conv, const torch::Tensor& x) {
  const torch::Tensor in = x.contiguous();
  const torch::Tensor w = conv.weight.contiguous();
  SparseConvShape s;
  s.in_channels = static_cast<int>(in.size(1));
  s.height = static_cast<int>(in.size(2));
  s.width = static_cast<int>(in.size(3));
  s.out_channels = static_cast<int>(w.size(0));
  s.stride = static_cast<int>((*conv.options.stride())[0]);
  s.padding = 1;
  torch::Tensor out = torch::empty({in.size(0), s.out_channels, s.OutHeight(), s.OutWidth()});
  std::vector<float> scratch(static_cast<size_t>(s.OutHeight()) * s.OutWidth() * s.out_channels);
  const int64_t in_size = in[0].numel(), out_size = out[0].numel();
  for (int64_t n = 0; n < in.size(0); ++n)
    SparseConv3x3(s, in.data_ptr<float>() + n * in_size, w.data_ptr<float>(), out.data_ptr<float>() + n * out_size, scratch.data());
  return out;
}

bool SparseApplies(const nn::Conv2dImpl& conv, const torch::Tensor& x) {
  const auto& o = conv.options;
  const auto* pad = c10::get_if<torch::ExpandingArray<2>>(&o.padding());
  return !torch::GradMode::is_enabled() && x.dim() == 4 && x.scalar_type() == torch::kFloat32 && x.device().is_cpu() &&
         (*o.kernel_size())[0] == 3 && (*o.kernel_size())[1] == 3 && pad != nullptr && (**pad)[0] == 1 && (**pad)[1] == 1 &&
         (*o.stride())[0] == (*o.stride())[1] && (*o.dilation())[0] == 1 && (*o.dilation())[1] == 1 && o.groups() == 1 &&
         !o.bias();
}

}  // namespace

torch::Tensor LidarBackboneImpl::first_layer(const torch::Tensor& x) {
  return sparse_first_layer && SparseApplies(*c1->conv, x) ? torch::relu(c1->bn->forward(SparseFirstConv(*c1->conv, x)))
                                                           : c1->forward(x);
}
torch::Tensor LidarBackboneImpl::forward(const torch::Tensor& x) { return c3->forward(c2->forward(first_layer(x))); }

InceptionBlockImpl::InceptionBlockImpl(int ch) {
  const int b = ch / 2;
  b1 = register_module("b1", ConvBnRelu(ch, b, 1, 1));
  b3 = register_module("b3", ConvBnRelu(ch, b, 1, 2));
  b5 = register_module("b5", ConvBnRelu(ch, b, 1, 4));
  project = register_module("project", nn::Conv2d(nn::Conv2dOptions(3 * b, ch, 1)));
}
torch::Tensor InceptionBlockImpl::Forward(const torch::Tensor& x, Int8Observer* observer, size_t index) {
  const std::array<torch::Tensor, 3> parts{b1->forward(x), b3->forward(x), b5->forward(x)};
  const torch::Tensor branches = torch::cat({parts[0], parts[1], parts[2]}, 1);
  if (!observer && tensor::Bf16Conv::Runs(precision, *this, *project, branches)) return bf16(*project, nullptr, branches).add_(x).relu_();
  const torch::Tensor p = tensor::OneDnnConv(*project, branches);
  const torch::Tensor out = torch::relu(x + p);
  if (observer) observer->Record(index, x, parts, p, out);
  return out;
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
namespace {

// The blocks' forward, recording every activation (calibration).
torch::Tensor ObservedBlocks(const nn::Sequential& blocks, Int8Observer& observer, const torch::Tensor& z) {
  torch::Tensor x = z;
  for (size_t i = 0; i < blocks->size(); ++i) x = blocks->ptr(i)->as<InceptionBlockImpl>()->Forward(x, &observer, i);
  return x;
}

}  // namespace

HeadOutput OutputNetworkImpl::forward(const torch::Tensor& z) {
  const bool inference = !is_training() && !torch::GradMode::is_enabled();
  const torch::Tensor f = inference && int8       ? int8->Forward(z)
                          : inference && observer ? ObservedBlocks(blocks, *observer, z)
                                                  : blocks->forward(z);
  const torch::Tensor d = tensor::OneDnnConv(*det, f);
  return {d.narrow(1, 0, 1), d.narrow(1, 1, kBoxValues), tensor::OneDnnConv(*fcst, f)};
}

PnpNetImpl::PnpNetImpl(const NetConfig& c) {
  backbone = register_module("backbone", LidarBackbone(c));
  head = register_module("head", OutputNetwork(c));
}

void SetConvPrecision(torch::nn::Module& net, Precision p) {
  for (const std::shared_ptr<nn::Module>& m : net.modules(/*include_self=*/true)) {
    if (auto* c = dynamic_cast<ConvBnReluImpl*>(m.get())) c->precision = p;
    if (auto* b = dynamic_cast<InceptionBlockImpl*>(m.get())) b->precision = p;
  }
}

void WriteGridRecord(torch::serialize::OutputArchive& out, const BevGrid& grid) {
  out.write("bev_grid", torch::tensor(GridRecord(grid), torch::kFloat64), /*is_buffer=*/true);
}

Status CheckGridRecord(torch::serialize::InputArchive& in, const BevGrid& grid, const std::string& path) {
  torch::Tensor t;
  BevGrid file_grid;  // no record: the default grid
  if (in.try_read("bev_grid", t, /*is_buffer=*/true)) {
    if (t.scalar_type() != torch::kFloat64 || t.dim() != 1) return DataLossError(path + ": malformed grid record");
    const torch::Tensor c = t.contiguous();
    V2V_ASSIGN_OR_RETURN(file_grid, GridFromRecord(std::vector<double>(c.data_ptr<double>(), c.data_ptr<double>() + c.numel())));
  }
  if (!SameGrid(file_grid, grid))
    return InvalidArgumentError(path + " was trained on another BEV grid (" + DescribeGrid(file_grid) + ") than the config's (" +
                                DescribeGrid(grid) + "): use the config it was trained with, or retrain");
  return Status::Ok();
}

Status SaveWeights(torch::nn::Module& module, const BevGrid& grid, const std::string& path) {
  const std::string tmp = path + ".tmp";
  try {
    torch::serialize::OutputArchive out;
    module.save(out);
    WriteGridRecord(out, grid);
    out.save_to(tmp);
  } catch (const std::exception& e) {
    return IoError("cannot write " + path + ": " + e.what());
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) return IoError("cannot move " + tmp + " to " + path + ": " + ec.message());
  return Status::Ok();
}

StatusOr<PnpNet> LoadPnpNet(const std::string& given, const BevGrid& grid, int z_channels) {
  const std::string path = ResolveModelPath(given);
  PnpNet net(NetConfig{grid.Channels(), z_channels});
  try {
    torch::serialize::InputArchive in;
    in.load_from(path);
    V2V_RETURN_IF_ERROR(CheckGridRecord(in, grid, path));
    net->load(in);
  } catch (const std::exception& e) {
    return DataLossError("cannot load weights " + path + " (missing, corrupt, or other channel counts than " +
                         std::to_string(grid.Channels()) + " in / " + std::to_string(z_channels) + " z): " +
                         std::string(e.what()).substr(0, 300));
  }
  net->eval();
  return net;
}

torch::Tensor PredictedBoxIou(const torch::Tensor& predicted, const torch::Tensor& target, double cell_m) {
  torch::NoGradGuard no_grad;
  auto plane = [](const torch::Tensor& t, int64_t k) { return t.narrow(1, k, 1); };
  const torch::Tensor g_norm = torch::clamp_min(torch::sqrt(plane(target, 4).square() + plane(target, 5).square()), 1e-6);
  const torch::Tensor gs = plane(target, 4) / g_norm, gc = plane(target, 5) / g_norm;
  const torch::Tensor p_norm = torch::clamp_min(torch::sqrt(plane(predicted, 4).square() + plane(predicted, 5).square()), 1e-6);
  const torch::Tensor cos_error = torch::clamp_min((plane(predicted, 4) * gs + plane(predicted, 5) * gc) / p_norm, 0.0);
  // The centre error in metres, in the ground truth's frame (u along its length).
  const torch::Tensor ex = (plane(predicted, 0) - plane(target, 0)) * cell_m, ey = (plane(predicted, 1) - plane(target, 1)) * cell_m;
  const torch::Tensor u = ex * gc + ey * gs, v = -ex * gs + ey * gc;
  const torch::Tensor gl = torch::exp(plane(target, 2)), gw = torch::exp(plane(target, 3));
  const torch::Tensor pl = torch::exp(torch::clamp(plane(predicted, 2), -2.0, 3.5));
  const torch::Tensor pw = torch::exp(torch::clamp(plane(predicted, 3), -2.0, 2.5));
  auto overlap = [](const torch::Tensor& centre, const torch::Tensor& a, const torch::Tensor& b) {
    return torch::clamp_min(torch::min(a / 2, centre + b / 2) - torch::max(-a / 2, centre - b / 2), 0.0);
  };
  const torch::Tensor inter = overlap(u, gl, pl) * overlap(v, gw, pw);
  const torch::Tensor iou = inter / torch::clamp_min(gl * gw + pl * pw - inter, 1e-6) * cos_error;
  return torch::where(g_norm > 1e-3, torch::nan_to_num(iou, 0.0, 0.0, 0.0), torch::zeros_like(iou));
}

LossTerms PnpLoss(const HeadOutput& out, const torch::Tensor& cls, const torch::Tensor& box, const torch::Tensor& fcst,
                  double box_beta, double iou_cell_m) {
  const torch::Tensor p = torch::sigmoid(out.score_logits);
  const torch::Tensor npos = torch::clamp_min(cls.sum(), 1.0);
  LossTerms l;
  if (iou_cell_m > 0) {
    const torch::Tensor quality = cls * PredictedBoxIou(out.box, box, iou_cell_m);
    const torch::Tensor ce = torch::binary_cross_entropy_with_logits(out.score_logits, quality, {}, {}, at::Reduction::None);
    l.cls = (torch::pow(torch::abs(quality - p), 2.0) * ce).sum() / npos;
  } else {
    const torch::Tensor ce = torch::binary_cross_entropy_with_logits(out.score_logits, cls, {}, {}, at::Reduction::None);
    const torch::Tensor pt = cls * p + (1 - cls) * (1 - p);
    const torch::Tensor alpha = cls * 0.25 + (1 - cls) * 0.75;
    l.cls = (alpha * torch::pow(1 - pt, 2.0) * ce).sum() / npos;
  }
  const torch::Tensor mask = cls;  // N x 1 x h x w, broadcast over value planes
  l.box = (torch::smooth_l1_loss(out.box, box, at::Reduction::None, box_beta) * mask).sum() / npos;
  l.forecast = (torch::smooth_l1_loss(out.forecast, fcst, at::Reduction::None) * mask).sum() / npos;
  l.total = l.cls + l.box + l.forecast;
  return l;
}

std::vector<ScoredDetection> DetectOnZ(const BevGrid& grid, OutputNetwork& head, const torch::Tensor& z,
                                       const DecodeOptions& options) {
  const HeadOutput out = head->forward(z);
  const torch::Tensor score = torch::sigmoid(out.score_logits).contiguous();
  const torch::Tensor box = out.box.contiguous(), fc = out.forecast.contiguous();
  return Decode(grid, score.data_ptr<float>(), box.data_ptr<float>(), fc.data_ptr<float>(), options);
}

}  // namespace v2v::perception
