#include "aggregation/bev_warp.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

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

namespace {

// grid_sample's bilinear, border-clamped, align_corners = false sampling for inference.
// Why by hand: this libtorch's CPU grid_sample recomputes every sample point's four taps
// and weights inside its channel loop and gathers across the NCHW planes; here the taps are
// computed once per cell and each channel plane (16 KB at z size, cache-resident) is
// gathered in turn — ~2x faster (64 x 100 x 40: 0.45 vs 0.82 ms, one core), a fifth of a
// sweep's aggregation before. The same formulas as grid_sample, equal up to float rounding
// (~1e-5 at unit-scale features).
torch::Tensor SampleAtNoGrad(const torch::Tensor& sender, const torch::Tensor& grid) {
  const torch::Tensor src = sender.contiguous();
  const torch::Tensor g = grid.to(torch::kFloat32).contiguous();
  const int64_t n = src.size(0), channels = src.size(1), rows = src.size(2), cols = src.size(3);
  const int64_t cells = g.size(1) * g.size(2);
  torch::Tensor out = torch::empty({n, channels, g.size(1), g.size(2)}, src.options());
  std::vector<int32_t> tap(static_cast<size_t>(4 * cells));
  std::vector<float> weight(static_cast<size_t>(4 * cells));
  const float frows = static_cast<float>(rows), fcols = static_cast<float>(cols);
  for (int64_t b = 0; b < n; ++b) {
    if (b == 0 || g.size(0) > 1) {
      const float* uv = g.data_ptr<float>() + (g.size(0) > 1 ? b * cells * 2 : 0);
      for (int64_t i = 0; i < cells; ++i) {
        // Un-normalise (align_corners = false) and clamp to the border, as grid_sample does
        // (max(0, NaN) is 0 here: a non-finite coordinate reads the first cell, never outside).
        // As one fused multiply-add, u * size / 2 + (size / 2 - 0.5), as its vector kernels
        // compute it (either way the coordinates agree to an ulp, ~1e-5 of a cell).
        const float x = std::min(std::max(0.0f, std::fma(uv[2 * i], fcols / 2, fcols / 2 - 0.5f)), fcols - 1);
        const float y = std::min(std::max(0.0f, std::fma(uv[2 * i + 1], frows / 2, frows / 2 - 0.5f)), frows - 1);
        const float x0 = std::floor(x), y0 = std::floor(y), x1 = x0 + 1, y1 = y0 + 1;
        const auto c0 = static_cast<int32_t>(x0), r0 = static_cast<int32_t>(y0);
        // A tap past the last row or column has weight 0 (grid_sample skips it); read the
        // last one instead, so every index stays inside the plane.
        const int32_t c1 = std::min<int32_t>(c0 + 1, static_cast<int32_t>(cols - 1));
        const int32_t r1 = std::min<int32_t>(r0 + 1, static_cast<int32_t>(rows - 1));
        const int32_t w = static_cast<int32_t>(cols);
        int32_t* t = &tap[4 * i];
        float* wt = &weight[4 * i];
        t[0] = r0 * w + c0, t[1] = r0 * w + c1, t[2] = r1 * w + c0, t[3] = r1 * w + c1;
        wt[0] = (x1 - x) * (y1 - y), wt[1] = (x - x0) * (y1 - y), wt[2] = (x1 - x) * (y - y0), wt[3] = (x - x0) * (y - y0);
      }
    }
    for (int64_t k = 0; k < channels; ++k) {
      const float* plane = src.data_ptr<float>() + (b * channels + k) * rows * cols;
      float* o = out.data_ptr<float>() + (b * channels + k) * cells;
      for (int64_t i = 0; i < cells; ++i) {
        const int32_t* t = &tap[4 * i];
        const float* wt = &weight[4 * i];
        o[i] = wt[0] * plane[t[0]] + wt[1] * plane[t[1]] + wt[2] * plane[t[2]] + wt[3] * plane[t[3]];
      }
    }
  }
  return out;
}

}  // namespace

torch::Tensor SampleAt(const torch::Tensor& sender, const torch::Tensor& grid) {
  namespace F = torch::nn::functional;
  const bool needs_grad = torch::GradMode::is_enabled() && (sender.requires_grad() || grid.requires_grad());
  if (!needs_grad && sender.scalar_type() == torch::kFloat32 && sender.device().is_cpu() && grid.device().is_cpu() &&
      sender.dim() == 4 && grid.dim() == 4 && grid.size(3) == 2 && (grid.size(0) == 1 || grid.size(0) == sender.size(0)) &&
      sender.size(2) * sender.size(3) < (int64_t{1} << 31) && sender.size(2) > 0 && sender.size(3) > 0)
    return SampleAtNoGrad(sender, grid);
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
