#include "perception/bev_grid.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace v2v::perception {
namespace {

size_t Index(const BevGrid& g, int ch, int r, int c) {
  return (static_cast<size_t>(ch) * g.Rows() + static_cast<size_t>(r)) * g.Cols() + static_cast<size_t>(c);
}

TEST(BevGridTest, GeometryCoversTheEvaluationRegion) {
  const BevGrid g;
  EXPECT_EQ(g.Rows(), 400);
  EXPECT_EQ(g.Cols(), 160);
  EXPECT_EQ(g.Channels(), 40);
  EXPECT_EQ(g.OutRows(), 100);
  EXPECT_EQ(g.OutCols(), 40);
  EXPECT_DOUBLE_EQ(g.OutCellX(0), -99.0);
  EXPECT_DOUBLE_EQ(g.OutCellY(39), 39.0);
}

TEST(BevGridTest, PointLandsInTheRightCellSliceAndSweep) {
  const BevGrid g;
  std::vector<float> out(static_cast<size_t>(g.Channels() * g.Rows() * g.Cols()), 7.0f);
  // x = 10.2 -> row (10.2 + 100) / 0.5 = 220; y = -3.3 -> col (36.7 / 0.5) = 73; z = 1.0 -> slice (1.2 / 0.5) = 2.
  const BevPoint now[] = {{10.2f, -3.3f, 1.0f, 0.5f}};
  // The previous sweep's frame is 2 m behind: its point at x = 8.2 is x = 10.2 now.
  const BevPoint before[] = {{8.2f, -3.3f, 1.0f, 0.5f}};
  const VoxelizeStats st = Voxelize(g, {{now, 1, Se2()}, {before, 1, Se2(2.0, 0.0, 0.0)}}, out.data());
  EXPECT_EQ(st.used, 2u);
  double total = 0;
  for (float v : out) total += v;
  EXPECT_EQ(total, 2.0) << "the buffer is cleared first";
  EXPECT_EQ(out[Index(g, 2, 220, 73)], 1.0f);
  EXPECT_EQ(out[Index(g, g.z_slices + 2, 220, 73)], 1.0f);
}

TEST(BevGridTest, RotationCompensationAndRejects) {
  const BevGrid g;
  std::vector<float> out(static_cast<size_t>(g.Channels() * g.Rows() * g.Cols()));
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const BevPoint pts[] = {{0.0f, 10.2f, 0.5f, 0}, {150.0f, 0.0f, 1.0f, 0}, {0.0f, 0.0f, 9.0f, 0}, {nan, 0.0f, 1.0f, 0}};
  // Rotated by -90 deg: (0, 10.2) in the sweep frame is (10.2, 0) now.
  const VoxelizeStats st = Voxelize(g, {{pts, 4, Se2(0.0, 0.0, -kPi / 2)}}, out.data());
  EXPECT_EQ(st.used, 1u);
  EXPECT_EQ(st.outside, 2u);
  EXPECT_EQ(st.invalid, 1u);
  EXPECT_EQ(out[Index(g, 1, 220, 80)], 1.0f);
  // More sweeps than the grid keeps are ignored, fewer leave zeros.
  EXPECT_EQ(Voxelize(g, {}, out.data()).used, 0u);
}

}  // namespace
}  // namespace v2v::perception

#include "perception/targets.h"

namespace v2v::perception {
namespace {

TEST(TargetsTest, DecodeInvertsTargets) {
  const BevGrid g;
  GroundTruthObject a{{Eigen::Vector2d(10.3, -4.1), 4.6, 1.9, 0.4}, {}};
  GroundTruthObject b{{Eigen::Vector2d(-50.2, 20.7), 12.0, 2.5, -2.0}, {}};
  for (int w = 0; w < kNumWaypoints; ++w) {
    a.forecast.waypoints[static_cast<size_t>(w)] = a.box.center + Eigen::Vector2d(2.0 * (w + 1), 0.1 * w);
    b.forecast.waypoints[static_cast<size_t>(w)] = b.box.center;
  }
  const CellTargets t = MakeTargets(g, {a, b});
  EXPECT_GE(t.positives, 2);
  const auto dets = Decode(g, t.cls.data(), t.box.data(), t.forecast.data());
  ASSERT_EQ(dets.size(), 2u) << "NMS keeps one detection per object";
  for (const ScoredDetection& d : dets) {
    const GroundTruthObject& o = (d.box.center - a.box.center).norm() < 1.0 ? a : b;
    EXPECT_NEAR(IoU(d.box, o.box), 1.0, 1e-4);
    EXPECT_NEAR((d.forecast.waypoints[5] - o.forecast.waypoints[5]).norm(), 0.0, 1e-4);
  }
}

TEST(TargetsTest, SmallObjectClaimsTheCellAtItsCentre) {
  const BevGrid g;
  const GroundTruthObject tiny{{Eigen::Vector2d(0.9, 0.9), 0.5, 0.5, 0.0}, {}};
  const CellTargets t = MakeTargets(g, {tiny});
  EXPECT_EQ(t.positives, 1);
}

}  // namespace
}  // namespace v2v::perception
