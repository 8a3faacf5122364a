#include "sim/scene.h"

#include <gtest/gtest.h>

#include "sim/traffic.h"

namespace v2v::sim {
namespace {

TEST(SceneTest, SameSeedSameSceneDifferentSeedDifferentScene) {
  const SimConfig c;
  const Scene a = GenerateScene(c, 1234), b = GenerateScene(c, 1234), d = GenerateScene(c, 1235);
  ASSERT_EQ(a.actors.size(), b.actors.size());
  ASSERT_EQ(a.city.buildings.size(), b.city.buildings.size());
  EXPECT_EQ(a.recording_actor, b.recording_actor);
  for (size_t i = 0; i < a.actors.size(); ++i) {
    for (double t : {0.0, 7.3, 24.9}) {
      const Se2 pa = a.actors[i].track.PoseAt(SimTime::FromSeconds(t));
      const Se2 pb = b.actors[i].track.PoseAt(SimTime::FromSeconds(t));
      ASSERT_EQ(pa.x(), pb.x());
      ASSERT_EQ(pa.y(), pb.y());
      ASSERT_EQ(pa.heading(), pb.heading());
    }
  }
  bool differs = a.actors.size() != d.actors.size();
  for (size_t i = 0; !differs && i < a.actors.size(); ++i)
    differs = a.actors[i].track.PoseAt(SimTime()).x() != d.actors[i].track.PoseAt(SimTime()).x();
  EXPECT_TRUE(differs);
}

TEST(SceneTest, WorldHasRoadsBuildingsParkedAndMovingVehiclesOfSeveralClasses) {
  const Scene s = GenerateScene(SimConfig(), 99);
  EXPECT_GT(s.city.buildings.size(), 40u);
  int parked = 0, moving = 0, classes[4] = {0, 0, 0, 0};
  for (const Actor& a : s.actors) {
    (a.parked ? parked : moving)++;
    classes[static_cast<int>(a.shape.cls)]++;
    EXPECT_GE(a.shape.parts.size(), 2u) << "vehicles are shaped by more than one box";
  }
  EXPECT_GT(parked, 10);
  EXPECT_GT(moving, 30);
  EXPECT_GT(classes[0], 0);
  EXPECT_GT(classes[1], 0);
  EXPECT_GT(classes[2] + classes[3], 0);
  EXPECT_FALSE(s.actors[static_cast<size_t>(s.recording_actor)].parked);
}

// Ground truth must never overlap (TCR of ground truth is 0), and speeds stay in 0-20 m/s.
TEST(SceneTest, TrafficIsCollisionFreeWithPlausibleSpeeds) {
  for (uint64_t seed : {5u, 6u}) {
    const Scene s = GenerateScene(SimConfig(), seed);
    int stopped_then_moved = 0;
    for (double t = -0.5; t < 28.0; t += 0.5) {
      const SimTime now = SimTime::FromSeconds(t);
      std::vector<RotatedBox> boxes;
      for (const Actor& a : s.actors) boxes.push_back(s.BoxAt(a.id, now));
      for (size_t i = 0; i < boxes.size(); ++i)
        for (size_t j = i + 1; j < boxes.size(); ++j)
          ASSERT_LT(IoU(boxes[i], boxes[j]), 1e-9) << "seed " << seed << " t " << t << " actors " << i << " " << j;
      for (const Actor& a : s.actors) {
        const double v = a.track.VelocityAt(now).norm();
        ASSERT_LE(v, 20.0 + 1e-6);
        ASSERT_GE(v, 0.0);
      }
    }
    int moving = 0, never_moved = 0;
    for (const Actor& a : s.actors) {
      if (a.parked) continue;
      ++moving;
      const double d = (a.track.PoseAt(SimTime::FromSeconds(25)).translation() -
                        a.track.PoseAt(SimTime::FromSeconds(0)).translation()).norm();
      if (d > 20) ++stopped_then_moved;
      if (d < 0.5) ++never_moved;
    }
    EXPECT_GT(stopped_then_moved, 10) << "traffic flows";
    // A red light lasts at most 24 s; vehicles held for the whole snippet mean a jammed junction.
    EXPECT_LT(never_moved, moving / 20 + 1) << "seed " << seed << ": " << never_moved << " of " << moving;
  }
}

TEST(SceneTest, VehiclesTurnAtIntersections) {
  const Scene s = GenerateScene(SimConfig(), 11);
  int turned = 0;
  for (const Actor& a : s.actors) {
    if (a.parked) continue;
    const double h0 = a.track.PoseAt(SimTime::FromSeconds(0)).heading();
    const double h1 = a.track.PoseAt(SimTime::FromSeconds(25)).heading();
    if (std::abs(WrapAngle(h1 - h0)) > 1.2) ++turned;
  }
  EXPECT_GT(turned, 5);
}

TEST(SceneTest, NoVehicleIsForcedThroughAStopLine) {
  SimConfig c;
  Rng city_rng(HashSeed(3, {1}));
  const City city = BuildCity(c.city, city_rng);
  Rng rng(HashSeed(3, {2}));
  TrafficStats stats;
  SimulateTraffic(city, c, SimTime::FromSeconds(-1), SimTime::FromSeconds(28.5), rng, &stats);
  EXPECT_EQ(stats.forced_stops, 0);
  EXPECT_GT(stats.moving, 0);
}

TEST(SceneTest, TriggerOffsetsDifferPerVehicleAndStayInRange) {
  const Scene s = GenerateScene(SimConfig(), 21);
  const SimDuration a = s.TriggerOffset(0), b = s.TriggerOffset(1);
  EXPECT_NE(a, b);
  for (int id = 0; id < 20; ++id) {
    EXPECT_GE(s.TriggerOffset(id).seconds(), 0.0);
    EXPECT_LT(s.TriggerOffset(id).seconds(), 0.1);
  }
  EXPECT_EQ(s.SweepStart(3, 10), s.FrameTime(10) + s.TriggerOffset(3));
}

}  // namespace
}  // namespace v2v::sim
