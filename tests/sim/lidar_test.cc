#include "sim/lidar.h"

#include <gtest/gtest.h>

#include <cstring>

#include "sim/sdv_selection.h"
#include "tests/sim/test_scenes.h"

namespace v2v::sim {
namespace {

using testing::AddActor;
using testing::BoxShape;
using testing::EmptyScene;

TEST(LidarTest, HorizontalRayHitsABoxFaceAtTheKnownDistance) {
  Scene s = EmptyScene();
  s.config.lidar.fov_down_deg = -0.5;  // two beams, at -0.5 and +0.5 deg
  s.config.lidar.fov_up_deg = 0.5;
  s.config.lidar.beams = 2;
  s.config.lidar.range_noise_m = 0.0;
  s.config.lidar.dropout = 0.0;
  const int sdv = AddActor(s, Se2(0, 0, 0), BoxShape(4, 2, 1.5), true);
  const int target = AddActor(s, Se2(20.0, 0, 0), BoxShape(4, 2, 4.0), true);  // near face at x = 18
  RayCaster dut(s);
  const LidarSweep sweep = dut.Cast(sdv, SimTime(), 1);
  int on_target = 0;
  for (const LidarPoint& p : sweep.points) {
    if (p.hit != target) continue;
    ++on_target;
    EXPECT_NEAR(p.x, 18.0, 1e-4);
    EXPECT_LE(std::abs(p.y), 1.0 + 1e-4);
  }
  // The box's near face spans atan(1/18) on each side: about 2 * 3.18 deg of 360 deg.
  EXPECT_NEAR(on_target, 2 * 2 * 2048 * std::atan(1.0 / 18.0) / (2 * kPi), 4);
  EXPECT_EQ(sweep.rays, 2 * 2048);
}

TEST(LidarTest, DownwardBeamsHitTheGroundAtTheirRange) {
  Scene s = EmptyScene();
  s.config.lidar.range_noise_m = 0.0;
  s.config.lidar.dropout = 0.0;
  const int sdv = AddActor(s, Se2(0, 0, 0), BoxShape(4, 2, 1.5), true);
  RayCaster dut(s);
  const LidarSweep sweep = dut.Cast(sdv, SimTime(), 1);
  ASSERT_FALSE(sweep.points.empty());
  const double z0 = 1.5 + s.config.lidar.mount_above_roof_m;
  double min_r = 1e9;
  for (const LidarPoint& p : sweep.points) {
    ASSERT_EQ(p.hit, kHitGround);
    ASSERT_NEAR(p.z, 0.0, 1e-4);
    min_r = std::min(min_r, std::hypot(static_cast<double>(p.x), static_cast<double>(p.y)));
  }
  EXPECT_NEAR(min_r, z0 / std::tan(DegToRad(25.0)), 1e-3);  // the lowest beam
}

TEST(LidarTest, ActorBehindABuildingIsHiddenFromOneSdvAndSeenByAnother) {
  Scene s = EmptyScene();
  OrientedBox3 wall;
  wall.footprint = RotatedBox{Eigen::Vector2d(15, 0), 4.0, 20.0, 0.0};
  wall.z_max = 12.0;
  s.city.buildings.push_back(wall);
  const int behind = AddActor(s, Se2(0, 0, kPi / 2), BoxShape(4, 2, 1.5), false);
  const int target = AddActor(s, Se2(30, 0, 0), BoxShape(4.5, 1.8, 1.5), true);  // the wall at x = 15 hides it
  RayCaster dut(s);
  const auto counts_hidden = PointsPerActor(dut.Cast(behind, SimTime(), 1), s.actors.size());
  EXPECT_EQ(counts_hidden[static_cast<size_t>(target)], 0);
  // An SDV beside the wall's end sees the target.
  const int viewer = AddActor(s, Se2(30, 25, -kPi / 2), BoxShape(4.5, 1.8, 1.5), true);
  RayCaster dut2(s);
  const auto counts_seen = PointsPerActor(dut2.Cast(viewer, SimTime(), 1), s.actors.size());
  EXPECT_GT(counts_seen[static_cast<size_t>(target)], 20);
}

TEST(LidarTest, RollingShutterDisplacesAFastActorByItsSpeedTimesFiringTime) {
  Scene s = EmptyScene();
  s.config.lidar.range_noise_m = 0.0;
  s.config.lidar.dropout = 0.0;
  const int sdv = AddActor(s, Se2(0, 0, 0), BoxShape(4, 2, 1.5), true);
  const double speed = 20.0;
  // To the left (azimuth 90 deg, fired about 25 ms into the sweep), driving along +x.
  const int fast = AddActor(s, Se2(0, 15, 0), BoxShape(4.5, 1.8, 1.5), false, Eigen::Vector2d(speed, 0));
  auto mean_x = [&](bool rolling, double* mean_t) {
    s.config.lidar.rolling_shutter = rolling;
    RayCaster dut(s);
    double sx = 0, st = 0;
    int n = 0;
    for (const LidarPoint& p : dut.Cast(sdv, SimTime(), 1).points) {
      if (p.hit != fast) continue;
      sx += p.x, st += p.time_s, ++n;
    }
    EXPECT_GT(n, 50);
    *mean_t = st / n;
    return sx / n;
  };
  double t_global = 0, t_rolling = 0;
  const double x_global = mean_x(false, &t_global);
  const double x_rolling = mean_x(true, &t_rolling);
  EXPECT_EQ(t_global, 0.0);
  EXPECT_NEAR(t_rolling, 0.025, 0.004);
  EXPECT_NEAR(x_rolling - x_global, speed * t_rolling, 0.08);
}

TEST(LidarTest, SweepIsIdenticalAcrossRunsAndThreadCounts) {
  const Scene s = GenerateScene(SimConfig(), 77);
  RayCaster dut(s);
  const int sdv = s.recording_actor;
  const LidarSweep a = dut.CastFrame(sdv, 30, 1);
  const LidarSweep b = dut.CastFrame(sdv, 30, 3);
  RayCaster other(s);
  const LidarSweep c = other.CastFrame(sdv, 30, 2);
  ASSERT_GT(a.points.size(), 30000u);
  ASSERT_EQ(a.points.size(), b.points.size());
  ASSERT_EQ(a.points.size(), c.points.size());
  for (size_t i = 0; i < a.points.size(); ++i) {
    ASSERT_EQ(0, std::memcmp(&a.points[i], &b.points[i], sizeof(LidarPoint))) << i;
    ASSERT_EQ(0, std::memcmp(&a.points[i], &c.points[i], sizeof(LidarPoint))) << i;
  }
}

TEST(LidarTest, RealSceneSweepHasNoiseDropoutAndAllHitKinds) {
  const Scene s = GenerateScene(SimConfig(), 78);
  RayCaster dut(s);
  const LidarSweep sweep = dut.CastFrame(s.recording_actor, 10, 2);
  int ground = 0, building = 0, vehicle = 0;
  for (const LidarPoint& p : sweep.points) {
    ASSERT_TRUE(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z));
    ASSERT_GE(p.intensity, 0.0f);
    ASSERT_LE(p.intensity, 1.0f);
    ASSERT_GE(p.time_s, 0.0f);
    ASSERT_LT(p.time_s, 0.1f);
    ASSERT_NE(p.hit, s.recording_actor) << "a LiDAR never sees its own vehicle";
    if (p.hit == kHitGround) ++ground;
    else if (p.hit == kHitBuilding) ++building;
    else ++vehicle;
  }
  EXPECT_GT(ground, 10000);
  EXPECT_GT(building, 1000);
  EXPECT_GT(vehicle, 100);
  EXPECT_LT(sweep.points.size(), static_cast<size_t>(sweep.rays * 0.98));  // dropout and no-returns
}

}  // namespace
}  // namespace v2v::sim
