#include "core/se3.h"

#include <gtest/gtest.h>

namespace v2v {
namespace {

TEST(Se3Test, YawOnlyPoseMatchesSe2) {
  const Se2 p2(4.0, -3.0, 0.9);
  const Se3 p3 = Se3::FromSe2(p2, 1.5);
  const Eigen::Vector3d q = p3 * Eigen::Vector3d(1.0, 2.0, 0.5);
  const Eigen::Vector2d q2 = p2 * Eigen::Vector2d(1.0, 2.0);
  EXPECT_NEAR(q.x(), q2.x(), 1e-12);
  EXPECT_NEAR(q.y(), q2.y(), 1e-12);
  EXPECT_NEAR(q.z(), 2.0, 1e-12);
  EXPECT_NEAR(p3.ToSe2().heading(), 0.9, 1e-12);
}

TEST(Se3Test, ComposeInverseIsIdentity) {
  const Se3 a = Se3::FromXyzRpy(1, 2, 3, 0.1, -0.2, 0.3);
  const Eigen::Vector3d p(0.5, -0.5, 2.0);
  EXPECT_NEAR(((a.inverse() * a) * p - p).norm(), 0.0, 1e-12);
}

TEST(Se3Test, HandComputedPitch) {
  // Pitch +90 deg about y maps x to -z.
  const Se3 a = Se3::FromXyzRpy(0, 0, 0, 0, kPi / 2, 0);
  const Eigen::Vector3d p = a * Eigen::Vector3d(1, 0, 0);
  EXPECT_NEAR(p.z(), -1.0, 1e-12);
  EXPECT_NEAR(p.x(), 0.0, 1e-12);
}

}  // namespace
}  // namespace v2v
