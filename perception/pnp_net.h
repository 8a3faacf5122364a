// The single-vehicle perception-and-prediction network (libtorch). Include only from .cc
// files that need tensors: torch headers cost ~25 s per translation unit.
//
//   BEV occupancy (C_in x H x W) --LidarBackbone: three 3x3 convs, strides 2, 1, 2-->
//   z (C x H/4 x W/4), the intermediate representation later issues compress and fuse
//   --OutputNetwork: four Inception-like blocks, then a detection head (1 score logit +
//   6 box values per cell) and a forecast head (12 waypoint values per cell).
// Backbone and output network are separate modules with z as the only thing between them.
// No ConvTranspose2d (slow with Debian's reference BLAS, DESIGN.md).
#pragma once

#include <torch/torch.h>

#include <string>

#include "core/inference_precision.h"
#include "core/status.h"
#include "perception/int8_head.h"
#include "perception/targets.h"
#include "tensor/onednn_conv.h"

namespace v2v::perception {

struct NetConfig {
  int in_channels = 40;
  int z_channels = 64;
};

struct ConvBnReluImpl : torch::nn::Module {
  ConvBnReluImpl(int in, int out, int stride, int dilation = 1);
  torch::Tensor forward(const torch::Tensor& x);
  torch::nn::Conv2d conv{nullptr};
  torch::nn::BatchNorm2d bn{nullptr};
  Precision precision = Precision::kFloat32;  // inference only (SetConvPrecision)
  tensor::Bf16Conv bf16;
};
TORCH_MODULE(ConvBnRelu);

struct LidarBackboneImpl : torch::nn::Module {
  explicit LidarBackboneImpl(const NetConfig& c);
  // Without autograd (inference) the first convolution runs on the occupied voxels only
  // (perception/sparse_conv.h), unless sparse_first_layer is off (benchmarks compare both).
  torch::Tensor forward(const torch::Tensor& x);
  torch::Tensor first_layer(const torch::Tensor& x);  // c1 only (benchmarks)
  ConvBnRelu c1{nullptr}, c2{nullptr}, c3{nullptr};
  bool sparse_first_layer = true;
};
TORCH_MODULE(LidarBackbone);

// Multi-scale context: 1x1, 3x3 and dilated 3x3 branches, concatenated, projected, residual.
struct InceptionBlockImpl : torch::nn::Module {
  explicit InceptionBlockImpl(int channels);
  torch::Tensor forward(const torch::Tensor& x) { return Forward(x, nullptr, 0); }
  // forward, and with an observer (float32 only) its activations recorded as block `index`.
  torch::Tensor Forward(const torch::Tensor& x, Int8Observer* observer, size_t index);
  ConvBnRelu b1{nullptr}, b3{nullptr}, b5{nullptr};
  torch::nn::Conv2d project{nullptr};
  Precision precision = Precision::kFloat32;  // of `project` (the branches have their own)
  tensor::Bf16Conv bf16;
};
TORCH_MODULE(InceptionBlock);

struct HeadOutput {
  torch::Tensor score_logits;  // N x 1 x h x w
  torch::Tensor box;           // N x 6 x h x w
  torch::Tensor forecast;      // N x 12 x h x w
};

struct OutputNetworkImpl : torch::nn::Module {
  explicit OutputNetworkImpl(const NetConfig& c);
  HeadOutput forward(const torch::Tensor& z);
  torch::nn::Sequential blocks{nullptr};
  torch::nn::Conv2d det{nullptr}, fcst{nullptr};
  // Inference only (eval mode, no autograd): the blocks at int8 when set (int8_head.h).
  std::shared_ptr<const Int8Blocks> int8;
  // When set, the float32 blocks record their activation ranges into it (calibration).
  std::shared_ptr<Int8Observer> observer;
};
TORCH_MODULE(OutputNetwork);

// The output network on z (1 x C x h x w), sigmoid on the scores, then Decode(): the
// detections every evaluator and vehicle publishes (a receiver passes its own footprint in
// `options`).
std::vector<ScoredDetection> DetectOnZ(const BevGrid& grid, OutputNetwork& head, const torch::Tensor& z,
                                       const DecodeOptions& options = DecodeOptions());

struct PnpNetImpl : torch::nn::Module {
  explicit PnpNetImpl(const NetConfig& c);
  HeadOutput forward(const torch::Tensor& bev) { return head->forward(backbone->forward(bev)); }
  LidarBackbone backbone{nullptr};
  OutputNetwork head{nullptr};
};
TORCH_MODULE(PnpNet);

// The inference precision of every dense conv in `net` (a PnpNet, its backbone or output
// network, or a module holding them, e.g. V2VNet's FusedPnp): inference_precision.h. Modules
// in training mode or under autograd run float32 whatever is set.
void SetConvPrecision(torch::nn::Module& net, Precision p);

// Weights files. Each carries the grid it was trained on ("bev_grid", grid_config.h);
// loading with another grid is kInvalidArgument naming both. A file without the record
// predates it and was trained on the default grid (the only one then).
void WriteGridRecord(torch::serialize::OutputArchive& out, const BevGrid& grid);
Status CheckGridRecord(torch::serialize::InputArchive& in, const BevGrid& grid, const std::string& path);
// A module's parameters and buffers plus the grid record, written atomically (never
// half-written). SavePnpNet: model.pt of the single-vehicle network.
Status SaveWeights(torch::nn::Module& module, const BevGrid& grid, const std::string& path);
inline Status SavePnpNet(PnpNet& net, const BevGrid& grid, const std::string& path) { return SaveWeights(*net, grid, path); }
// In eval mode. Missing / corrupt file, another grid or other channel counts: clear errors.
StatusOr<PnpNet> LoadPnpNet(const std::string& path, const BevGrid& grid, int z_channels = 64);

struct LossTerms {
  torch::Tensor total, cls, box, forecast;
};
// Focal loss (alpha 0.25, gamma 2) on scores normalised by positives; smooth-l1 on box
// and forecast values at positive cells. box_beta: the box term's smooth-l1 threshold (in
// the target's units: cells for the centre offset). At 1 (pretraining's) every sub-cell
// error is in the quadratic zone, where the gradient fades as the box gets close; a
// smaller one keeps pulling at errors of a few tenths of a metre, which IoU 0.7 needs.
//
// iou_cell_m > 0 (the output cell's size in metres) makes the score IoU-aware: a positive
// cell's score target is the IoU of the box it predicts with its ground truth (detached;
// the boxes compared in the ground truth's frame at its heading, times the cosine of the
// heading error, clamped at 0), under the quality focal loss |target - p|^2 · BCE (Li et al.,
// Generalized Focal Loss, 2020), so that a box that would miss IoU 0.7 ranks below one that
// would not (issue 22: strict-IoU AP).
LossTerms PnpLoss(const HeadOutput& out, const torch::Tensor& cls, const torch::Tensor& box, const torch::Tensor& fcst,
                  double box_beta = 1.0, double iou_cell_m = 0);
// That IoU per cell (N x 1 x h x w; 0 where `box` is no target's), from predicted and target
// box planes (N x 6 x h x w, targets.h's encoding) and the output cell's size.
torch::Tensor PredictedBoxIou(const torch::Tensor& predicted, const torch::Tensor& target, double cell_m);

}  // namespace v2v::perception
