#include "aggregation/bev_warp.h"

#include <Eigen/Dense>
#include <cmath>

namespace v2v::aggregation {

torch::Tensor WarpTheta(const Se2& T_k_i, const perception::BevGrid& g) {
  const double lx = g.x_max - g.x_min, ly = g.y_max - g.y_min;
  // grid_sample's coordinates are (u, v) = (column, row) in [-1, 1], cell centres at
  // (2 (index + 0.5) / size - 1): u is linear in y, v linear in x.
  Eigen::Matrix3d norm_to_metric;  // (u, v, 1) -> (x, y, 1)
  norm_to_metric << 0, lx / 2, g.x_min + lx / 2,  //
      ly / 2, 0, g.y_min + ly / 2,                 //
      0, 0, 1;
  const Eigen::Matrix3d metric_to_norm = norm_to_metric.inverse();
  const Se2 T_i_k = T_k_i.inverse();
  Eigen::Matrix3d k_to_i = Eigen::Matrix3d::Identity();
  k_to_i.topLeftCorner<2, 2>() = T_i_k.rotation();
  k_to_i.topRightCorner<2, 1>() = T_i_k.translation();
  const Eigen::Matrix3d theta = metric_to_norm * k_to_i * norm_to_metric;
  torch::Tensor t = torch::empty({2, 3}, torch::kFloat64);
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 3; ++c) t[r][c] = theta(r, c);
  return t.to(torch::kFloat32);
}

WarpSampling SamplingFor(const Se2& T_k_i, const perception::BevGrid& g, const torch::TensorOptions& options) {
  namespace F = torch::nn::functional;
  const int64_t rows = g.OutRows(), cols = g.OutCols();
  WarpSampling w;
  const torch::Tensor grid = F::affine_grid(WarpTheta(T_k_i, g).unsqueeze(0), {1, 1, rows, cols}, false).contiguous();
  // Mask and sub-cell offsets in one pass over the cells (a dozen whole-map tensor ops
  // before: their per-op overhead was most of a sender's warp set-up).
  torch::Tensor mask = torch::empty({1, 1, rows, cols}), offset = torch::empty({1, 2, rows, cols});
  const float* uv = grid.data_ptr<float>();
  float* m = mask.data_ptr<float>();
  float* ox = offset.data_ptr<float>();
  float* oy = ox + rows * cols;
  const float c = static_cast<float>(std::cos(T_k_i.heading())), s = static_cast<float>(std::sin(T_k_i.heading()));
  const float frows = static_cast<float>(rows), fcols = static_cast<float>(cols);
  for (int64_t i = 0; i < rows * cols; ++i) {
    const float u = uv[2 * i], v = uv[2 * i + 1];
    const bool inside = std::abs(u) <= 1 && std::abs(v) <= 1;
    m[i] = inside ? 1.0f : 0.0f;
    if (!inside) {
      ox[i] = oy[i] = 0;
      continue;
    }
    // Continuous sender cell coordinates of the sample point (align_corners = false: index =
    // ((coord + 1) * size - 1) / 2); v runs along rows (x), u along columns (y).
    const float row = ((v + 1) * frows - 1) / 2, col = ((u + 1) * fcols - 1) / 2;
    const float dx = row - std::nearbyint(row), dy = col - std::nearbyint(col);  // sender frame, ties to even as torch::round
    ox[i] = c * dx - s * dy;
    oy[i] = s * dx + c * dy;
  }
  w.grid = grid.to(options);
  w.mask = mask.to(options);
  w.subcell_offset = offset.to(options);
  return w;
}

torch::Tensor SampleAt(const torch::Tensor& sender, const torch::Tensor& grid) {
  namespace F = torch::nn::functional;
  const torch::Tensor gr = grid.size(0) == sender.size(0) ? grid : grid.expand({sender.size(0), -1, -1, -1});
  return F::grid_sample(sender, gr, F::GridSampleFuncOptions().mode(torch::kBilinear).padding_mode(torch::kBorder).align_corners(false));
}

Warped WarpToReceiver(const torch::Tensor& sender, const Se2& T_k_i, const perception::BevGrid& g) {
  TORCH_CHECK(sender.size(2) == g.OutRows() && sender.size(3) == g.OutCols(), "WarpToReceiver: map is not the grid's z size");
  const WarpSampling s = SamplingFor(T_k_i, g, sender.options());
  Warped w;
  w.mask = s.mask.expand({sender.size(0), 1, -1, -1});
  w.features = SampleAt(sender, s.grid) * w.mask;
  w.subcell_offset = s.subcell_offset.expand({sender.size(0), 2, -1, -1});
  return w;
}

std::pair<torch::Tensor, torch::Tensor> MaskedMean(const std::vector<torch::Tensor>& messages,
                                                   const std::vector<torch::Tensor>& masks) {
  TORCH_CHECK(!messages.empty() && messages.size() == masks.size(), "MaskedMean needs one mask per message");
  torch::Tensor sum = torch::zeros_like(messages[0]), coverage = torch::zeros_like(masks[0]);
  for (size_t i = 0; i < messages.size(); ++i) {
    sum = sum + messages[i] * masks[i];
    coverage = coverage + masks[i];
  }
  return {sum / torch::clamp_min(coverage, 1.0), coverage};
}

}  // namespace v2v::aggregation
