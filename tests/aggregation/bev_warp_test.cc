// The pairwise warp must be right for any receiver and any pose (public code has shipped an
// identity warp by mistake: OpenCOOD #13, #65).
#include "aggregation/bev_warp.h"

#include <gtest/gtest.h>

#include <cmath>

namespace v2v::aggregation {
namespace {

const perception::BevGrid kGrid;

// Index of the z cell containing metric point (x, y), or -1 outside.
std::pair<int, int> CellOf(double x, double y) {
  const int r = static_cast<int>(std::floor((x - kGrid.x_min) / kGrid.OutCell()));
  const int c = static_cast<int>(std::floor((y - kGrid.y_min) / kGrid.OutCell()));
  if (r < 0 || r >= kGrid.OutRows() || c < 0 || c >= kGrid.OutCols()) return {-1, -1};
  return {r, c};
}

torch::Tensor Blob(int r, int c) {
  torch::Tensor t = torch::zeros({1, 1, kGrid.OutRows(), kGrid.OutCols()});
  for (int dr = -1; dr <= 1; ++dr)
    for (int dc = -1; dc <= 1; ++dc) t[0][0][r + dr][c + dc] = (dr == 0 && dc == 0) ? 1.0 : 0.5;
  return t;
}

struct Case {
  double tx, ty, heading_deg;
};

class WarpGeometry : public ::testing::TestWithParam<Case> {};

TEST_P(WarpGeometry, ABlobLandsWhereThePosesSayAndMaskIsExactlyTheOverlap) {
  const Case k = GetParam();
  const Se2 T_k_i(k.tx, k.ty, k.heading_deg * M_PI / 180.0);
  // A blob at sender cell (60, 25): metric centre -> receiver frame.
  const int r = 60, c = 25;
  const Eigen::Vector2d p_i(kGrid.OutCellX(r), kGrid.OutCellY(c));
  const Eigen::Vector2d p_k = T_k_i * p_i;
  const Warped w = WarpToReceiver(Blob(r, c), T_k_i, kGrid);
  const auto [er, ec] = CellOf(p_k.x(), p_k.y());
  ASSERT_GE(er, 0) << "test pose must keep the blob in view";
  const torch::Tensor f = w.features[0][0];
  const int64_t arg = f.argmax().item<int64_t>();
  const int ar = static_cast<int>(arg / kGrid.OutCols()), ac = static_cast<int>(arg % kGrid.OutCols());
  EXPECT_LE(std::abs(ar - er), 1) << "expected row " << er << ", got " << ar;
  EXPECT_LE(std::abs(ac - ec), 1) << "expected col " << ec << ", got " << ac;
  // The mask, cell by cell, against an independent computation of the overlap.
  const Se2 T_i_k = T_k_i.inverse();
  int mismatches = 0;
  for (int rr = 0; rr < kGrid.OutRows(); ++rr)
    for (int cc = 0; cc < kGrid.OutCols(); ++cc) {
      const Eigen::Vector2d q = T_i_k * Eigen::Vector2d(kGrid.OutCellX(rr), kGrid.OutCellY(cc));
      const bool inside = q.x() >= kGrid.x_min - 1e-4 && q.x() <= kGrid.x_max + 1e-4 && q.y() >= kGrid.y_min - 1e-4 &&
                          q.y() <= kGrid.y_max + 1e-4;
      const bool edge = std::fabs(q.x() - kGrid.x_min) < 1e-3 || std::fabs(q.x() - kGrid.x_max) < 1e-3 ||
                        std::fabs(q.y() - kGrid.y_min) < 1e-3 || std::fabs(q.y() - kGrid.y_max) < 1e-3;
      if (!edge && inside != (w.mask[0][0][rr][cc].item<float>() > 0.5f)) ++mismatches;
    }
  EXPECT_EQ(mismatches, 0);
}

TEST_P(WarpGeometry, ThereAndBackReturnsTheOriginalInsideTheOverlap) {
  const Case k = GetParam();
  const Se2 T_k_i(k.tx, k.ty, k.heading_deg * M_PI / 180.0);
  // A smooth map (bilinear resampling is exact enough on it).
  const torch::Tensor xs = torch::arange(kGrid.OutRows()).to(torch::kFloat).view({1, 1, -1, 1});
  const torch::Tensor ys = torch::arange(kGrid.OutCols()).to(torch::kFloat).view({1, 1, 1, -1});
  const torch::Tensor map = torch::sin(xs / 9.0) * torch::cos(ys / 7.0) + 2.0;
  const Warped there = WarpToReceiver(map, T_k_i, kGrid);
  const Warped back = WarpToReceiver(there.features, T_k_i.inverse(), kGrid);
  // Cells whose round trip stays inside both grids, away from the overlap's border.
  const torch::Tensor inside = (torch::max_pool2d(1 - back.mask * WarpToReceiver(there.mask, T_k_i.inverse(), kGrid).features, 5, 1, 2) == 0);
  ASSERT_GT(inside.sum().item<int64_t>(), 100);
  const torch::Tensor err = ((back.features - map).abs() * inside).max();
  EXPECT_LT(err.item<float>(), 0.05f);
}

// The sub-cell offset, cell by cell, against an independent computation: receiver cell c's
// centre in the sender's frame, minus the nearest sender cell centre, in cells, rotated into
// the receiver's frame; zero outside the overlap.
TEST_P(WarpGeometry, SubCellOffsetIsWhereTheSampleFallsInTheSendersCell) {
  const Case k = GetParam();
  const Se2 T_k_i(k.tx + 0.37, k.ty - 0.61, k.heading_deg * M_PI / 180.0);  // off the cell lattice
  const Warped w = WarpToReceiver(torch::ones({1, 1, kGrid.OutRows(), kGrid.OutCols()}), T_k_i, kGrid);
  ASSERT_EQ(w.subcell_offset.sizes(), (std::vector<int64_t>{1, 2, kGrid.OutRows(), kGrid.OutCols()}));
  const Se2 T_i_k = T_k_i.inverse();
  const double cell = kGrid.OutCell();
  int checked = 0;
  double worst = 0;
  for (int rr = 0; rr < kGrid.OutRows(); rr += 3)
    for (int cc = 0; cc < kGrid.OutCols(); cc += 3) {
      const Eigen::Vector2d q = T_i_k * Eigen::Vector2d(kGrid.OutCellX(rr), kGrid.OutCellY(cc));
      const double fr = (q.x() - kGrid.x_min) / cell - 0.5, fc = (q.y() - kGrid.y_min) / cell - 0.5;
      const double dr = fr - std::round(fr), dc = fc - std::round(fc);
      const float mx = w.subcell_offset[0][0][rr][cc].item<float>(), my = w.subcell_offset[0][1][rr][cc].item<float>();
      if (w.mask[0][0][rr][cc].item<float>() == 0.0f) {
        EXPECT_EQ(mx, 0.0f);
        EXPECT_EQ(my, 0.0f);
        continue;
      }
      if (std::fabs(std::fabs(dr) - 0.5) < 1e-3 || std::fabs(std::fabs(dc) - 0.5) < 1e-3) continue;  // rounding tie
      const Eigen::Vector2d expected = T_k_i.rotation() * Eigen::Vector2d(dr, dc);
      worst = std::max({worst, std::fabs(mx - expected.x()), std::fabs(my - expected.y())});
      ++checked;
    }
  EXPECT_GT(checked, 50);
  EXPECT_LT(worst, 2e-3);
}

TEST(Warp, SubCellOffsetOfAPureTranslation) {
  // 0.3 cell along x: every receiver cell samples 0.3 cell before a sender centre.
  const Warped w = WarpToReceiver(torch::ones({1, 1, kGrid.OutRows(), kGrid.OutCols()}), Se2(0.3 * kGrid.OutCell(), 0, 0), kGrid);
  const torch::Tensor inner = w.subcell_offset.narrow(2, 2, kGrid.OutRows() - 4);
  EXPECT_NEAR(inner.select(1, 0).min().item<float>(), -0.3f, 1e-4);
  EXPECT_NEAR(inner.select(1, 0).max().item<float>(), -0.3f, 1e-4);
  EXPECT_NEAR(inner.select(1, 1).abs().max().item<float>(), 0.0f, 1e-4);
  EXPECT_LT(WarpToReceiver(torch::ones({1, 1, kGrid.OutRows(), kGrid.OutCols()}), Se2(), kGrid).subcell_offset.abs().max().item<float>(), 1e-4f);
}

INSTANTIATE_TEST_SUITE_P(Poses, WarpGeometry,
                         ::testing::Values(Case{0, 0, 0}, Case{20, 0, 0}, Case{-15, 8, 0}, Case{0, 0, 30}, Case{10, -5, 30},
                                           Case{-30, 4, -75}, Case{5, 5, 180}, Case{40, -10, 90}));

TEST(Warp, IdentityPoseIsTheIdentity) {
  torch::manual_seed(1);
  const torch::Tensor x = torch::rand({2, 3, kGrid.OutRows(), kGrid.OutCols()});
  const Warped w = WarpToReceiver(x, Se2(), kGrid);
  EXPECT_TRUE(torch::allclose(w.features, x, 1e-4, 1e-5));
  EXPECT_EQ(w.mask.sum().item<float>(), 2.0f * kGrid.OutRows() * kGrid.OutCols());
}

TEST(Warp, SenderEntirelyOutsideTheOverlapGivesAnEmptyMask) {
  const Warped w = WarpToReceiver(torch::ones({1, 2, kGrid.OutRows(), kGrid.OutCols()}), Se2(500, 0, 0), kGrid);
  EXPECT_EQ(w.mask.sum().item<float>(), 0.0f);
  EXPECT_EQ(w.features.abs().sum().item<float>(), 0.0f);
}

// Inference samples by hand (bev_warp.cc); it must be grid_sample's function: same taps,
// same border clamping, for batches, shared and per-item grids, crops, and points outside.
TEST(SampleAt, WithoutAutogradEqualsGridSampleAndWithAutogradIsGridSample) {
  namespace F = torch::nn::functional;
  const auto options = F::GridSampleFuncOptions().mode(torch::kBilinear).padding_mode(torch::kBorder).align_corners(false);
  torch::manual_seed(3);
  const torch::Tensor x = torch::randn({2, 5, kGrid.OutRows(), kGrid.OutCols()});
  for (const Case& pose : {Case{0, 0, 0}, Case{-30, 4, -75}, Case{40, -10, 90}, Case{150, 0, 10}}) {
    const WarpSampling ws = SamplingFor(Se2(pose.tx, pose.ty, pose.heading_deg * M_PI / 180), kGrid, x.options());
    const torch::Tensor crop = ws.grid.narrow(1, 7, 33).narrow(2, 3, 21);
    for (const torch::Tensor& g : {ws.grid, crop}) {
      const torch::Tensor expected = F::grid_sample(x, g.expand({2, -1, -1, -1}), options);
      torch::Tensor fast;
      {
        torch::NoGradGuard no_grad;
        fast = SampleAt(x, g);
      }
      ASSERT_EQ(fast.sizes(), expected.sizes());
      // A wrong tap or weight is off by O(1); a sample coordinate rounded one ulp apart
      // (~1e-5 of a cell) moves a value by ~1e-5.
      EXPECT_TRUE(torch::allclose(fast, expected, 1e-4, 1e-4)) << (fast - expected).abs().max().item<float>();
    }
  }
  // Points far outside and non-finite ones read the border, never outside the map.
  torch::Tensor wild = torch::rand({2, 4, 6, 2}) * 8 - 4;
  wild[0][0][0][0] = std::nanf("");
  wild[1][1][1][1] = INFINITY;
  torch::Tensor fast;
  {
    torch::NoGradGuard no_grad;
    fast = SampleAt(x, wild);
  }
  EXPECT_TRUE(torch::isfinite(fast).all().item<bool>());
  const torch::Tensor finite = torch::nan_to_num(wild, 0.0, 4.0, -4.0);
  EXPECT_TRUE(torch::allclose(fast.narrow(2, 1, 3), F::grid_sample(x, finite, options).narrow(2, 1, 3), 1e-4, 1e-4));
  // Training differentiates through the sample.
  const torch::Tensor leaf = x.clone().requires_grad_(true);
  SampleAt(leaf, SamplingFor(Se2(10, 2, 0.3), kGrid, x.options()).grid).sum().backward();
  EXPECT_GT(leaf.grad().abs().sum().item<float>(), 0.0f);
}

TEST(MaskedMean, IgnoresMaskedCellsAndLeavesUncoveredCellsZero) {
  const torch::Tensor a = torch::full({1, 1, 2, 2}, 4.0), b = torch::full({1, 1, 2, 2}, 2.0);
  torch::Tensor ma = torch::ones({1, 1, 2, 2}), mb = torch::zeros({1, 1, 2, 2});
  mb[0][0][0][0] = 1;
  ma[0][0][1][1] = 0;
  const auto [mean, coverage] = MaskedMean({a, b}, {ma, mb});
  EXPECT_FLOAT_EQ(mean[0][0][0][0].item<float>(), 3.0f);  // both cover
  EXPECT_FLOAT_EQ(mean[0][0][0][1].item<float>(), 4.0f);  // only a: not (4 + 0) / 2
  EXPECT_FLOAT_EQ(mean[0][0][1][1].item<float>(), 0.0f);  // nobody
  EXPECT_FLOAT_EQ(coverage[0][0][0][0].item<float>(), 2.0f);
  // Permuting the senders does not change the result.
  EXPECT_TRUE(torch::equal(MaskedMean({b, a}, {mb, ma}).first, mean));
}

}  // namespace
}  // namespace v2v::aggregation
