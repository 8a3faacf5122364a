#include "core/se2.h"

#include <gtest/gtest.h>

namespace v2v {
namespace {

TEST(Se2Test, TransformsPointsByRotationThenTranslation) {
  const Se2 t(1.0, 2.0, kPi / 2);
  const Eigen::Vector2d p = t * Eigen::Vector2d(1.0, 0.0);
  EXPECT_NEAR(p.x(), 1.0, 1e-12);
  EXPECT_NEAR(p.y(), 3.0, 1e-12);
}

TEST(Se2Test, ComposeAndInverse) {
  const Se2 a(3.0, -1.0, 0.7), b(-2.0, 5.0, -2.1);
  const Se2 ab = a * b;
  const Eigen::Vector2d p(0.3, -0.8);
  EXPECT_NEAR((ab * p - a * (b * p)).norm(), 0.0, 1e-12);
  const Se2 id = a * a.inverse();
  EXPECT_NEAR(id.x(), 0.0, 1e-12);
  EXPECT_NEAR(id.y(), 0.0, 1e-12);
  EXPECT_NEAR(id.heading(), 0.0, 1e-12);
}

TEST(Se2Test, HeadingWrapsAndInterpolatesTheShortWay) {
  EXPECT_NEAR(Se2(0, 0, 3 * kPi).heading(), kPi, 1e-12);
  EXPECT_NEAR(WrapAngle(-kPi), kPi, 1e-12);
  const Se2 a(0, 0, kPi - 0.1), b(2, 0, -kPi + 0.1);
  const Se2 m = Se2::Interpolate(a, b, 0.5);
  EXPECT_NEAR(std::abs(m.heading()), kPi, 1e-12);
  EXPECT_NEAR(m.x(), 1.0, 1e-12);
}

}  // namespace
}  // namespace v2v
