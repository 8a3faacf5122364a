#include "core/rotated_box.h"

#include <gtest/gtest.h>

#include <cmath>

namespace v2v {
namespace {

RotatedBox Box(double x, double y, double l, double w, double h) { return {Eigen::Vector2d(x, y), l, w, h}; }

TEST(RotatedBoxTest, IdenticalBoxesHaveIouOne) {
  EXPECT_NEAR(IoU(Box(1, 2, 4, 2, 0.3), Box(1, 2, 4, 2, 0.3)), 1.0, 1e-12);
}

TEST(RotatedBoxTest, AxisAlignedHalfOverlap) {
  // 2x2 squares offset by 1 in x: intersection 2, union 6.
  EXPECT_NEAR(IoU(Box(0, 0, 2, 2, 0), Box(1, 0, 2, 2, 0)), 1.0 / 3.0, 1e-12);
}

TEST(RotatedBoxTest, SquareAndItsFortyFiveDegreeRotation) {
  // Unit-half-size square vs the same rotated 45 deg: intersection is a regular octagon
  // of area 8 (sqrt(2) - 1); union = 2 * 4 - inter.
  const double inter = 8.0 * (std::sqrt(2.0) - 1.0);
  EXPECT_NEAR(IntersectionArea(Box(0, 0, 2, 2, 0), Box(0, 0, 2, 2, kPi / 4)), inter, 1e-12);
  EXPECT_NEAR(IoU(Box(0, 0, 2, 2, 0), Box(0, 0, 2, 2, kPi / 4)), inter / (8.0 - inter), 1e-12);
}

TEST(RotatedBoxTest, PerpendicularCross) {
  // 4x1 and 1x4 crossing at the centre: intersection 1, union 7.
  EXPECT_NEAR(IoU(Box(0, 0, 4, 1, 0), Box(0, 0, 4, 1, kPi / 2)), 1.0 / 7.0, 1e-12);
}

TEST(RotatedBoxTest, DisjointTouchingAndDegenerate) {
  EXPECT_EQ(IoU(Box(0, 0, 2, 2, 0), Box(5, 0, 2, 2, 0.4)), 0.0);
  EXPECT_NEAR(IoU(Box(0, 0, 2, 2, 0), Box(2, 0, 2, 2, 0)), 0.0, 1e-12);  // edge contact
  EXPECT_EQ(IoU(Box(0, 0, 0, 2, 0), Box(0, 0, 2, 2, 0)), 0.0);
  EXPECT_FALSE(BoxesOverlap(Box(0, 0, 2, 2, 0), Box(2.01, 0, 2, 2, 0)));
  EXPECT_TRUE(BoxesOverlap(Box(0, 0, 2, 2, 0), Box(1.99, 0, 2, 2, 0)));
}

TEST(RotatedBoxTest, ContainedBox) {
  EXPECT_NEAR(IoU(Box(0, 0, 4, 4, 0.2), Box(0.1, 0.1, 1, 1, 1.0)), 1.0 / 16.0, 1e-12);
}

TEST(RotatedBoxTest, CornersAndTransform) {
  const RotatedBox b = Box(1, 1, 4, 2, kPi / 2);
  const auto c = b.Corners();
  EXPECT_NEAR(c[0].x(), 2.0, 1e-12);  // front-right: +l/2 along heading (+y), -w/2 across (+x)
  EXPECT_NEAR(c[0].y(), 3.0, 1e-12);
  EXPECT_TRUE(b.Contains(Eigen::Vector2d(1.9, 2.9)));
  EXPECT_FALSE(b.Contains(Eigen::Vector2d(2.1, 1.0)));
  const RotatedBox t = b.Transformed(Se2(0, 0, -kPi / 2));
  EXPECT_NEAR(t.center.x(), 1.0, 1e-12);
  EXPECT_NEAR(t.center.y(), -1.0, 1e-12);
  EXPECT_NEAR(t.heading, 0.0, 1e-12);
}

}  // namespace
}  // namespace v2v
