#include "core/trajectory.h"

#include <gtest/gtest.h>

namespace v2v {
namespace {

TEST(TrajectoryTest, WaypointsEveryHalfSecondToThreeSeconds) {
  EXPECT_EQ(kNumWaypoints, 6);
  EXPECT_EQ((WaypointStep() * kNumWaypoints).seconds(), 3.0);
  Trajectory a, b;
  for (int i = 0; i < kNumWaypoints; ++i) {
    a.waypoints[static_cast<size_t>(i)] = Eigen::Vector2d(i + 1.0, 0.0);
    b.waypoints[static_cast<size_t>(i)] = Eigen::Vector2d(i + 1.0, 0.5 * (i + 1));
  }
  EXPECT_EQ(a.At(1.0).x(), 2.0);
  EXPECT_EQ(a.At(3.0).x(), 6.0);
  EXPECT_NEAR(WaypointError(a, b, 5), 3.0, 1e-12);
}

}  // namespace
}  // namespace v2v
