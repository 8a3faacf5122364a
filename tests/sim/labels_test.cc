#include "sim/labels.h"

#include <gtest/gtest.h>

#include "sim/lidar.h"
#include "sim/sdv_selection.h"

namespace v2v::sim {
namespace {

TEST(LabelsTest, FutureWaypointsAndPastPosesMatchTheTracks) {
  const Scene s = GenerateScene(SimConfig(), 31);
  const int frame = 40;
  const FrameLabels labels = LabelFrame(s, frame, s.recording_actor, {s.recording_actor});
  ASSERT_FALSE(labels.objects.empty());
  const Se2 to_ego = s.actors[static_cast<size_t>(s.recording_actor)].track.PoseAt(labels.time).inverse();
  for (const ObjectLabel& o : labels.objects) {
    const ActorTrack& tr = s.actors[static_cast<size_t>(o.actor)].track;
    for (int i = 0; i < kNumWaypoints; ++i) {
      const Eigen::Vector2d want = to_ego * tr.PoseAt(labels.time + SimDuration::Milliseconds(500 * (i + 1))).translation();
      EXPECT_NEAR((o.future.waypoints[static_cast<size_t>(i)] - want).norm(), 0.0, 1e-9);
    }
    const Eigen::Vector2d past = to_ego * tr.PoseAt(labels.time - SimDuration::Milliseconds(500)).translation();
    EXPECT_NEAR((o.past[4] - past).norm(), 0.0, 1e-9);
    EXPECT_TRUE(EvalRegion().Contains(o.box.center));
    if (o.parked) {
      EXPECT_NEAR((o.future.waypoints[5] - o.box.center).norm(), 0.0, 1e-9);
    }
  }
}

TEST(LabelsTest, MovingObjectsFutureDisplacementMatchesSpeed) {
  const Scene s = GenerateScene(SimConfig(), 32);
  const FrameLabels labels = LabelFrame(s, 100, s.recording_actor, {s.recording_actor});
  int checked = 0;
  for (const ObjectLabel& o : labels.objects) {
    const double v = o.velocity.norm();
    if (v < 5) continue;
    // In 0.5 s an object at speed v moves about v * 0.5 m (IDM changes speed slowly).
    EXPECT_NEAR((o.future.waypoints[0] - o.box.center).norm(), 0.5 * v, 0.25 * v);
    ++checked;
  }
  EXPECT_GT(checked, 0);
}

TEST(LabelsTest, VisibilityCountsAndSdvFlags) {
  const Scene s = GenerateScene(SimConfig(), 33);
  std::vector<int> sdvs = SelectSdvs(s, 50, 1.0);
  ASSERT_GE(sdvs.size(), 2u);
  sdvs.resize(3 < sdvs.size() ? 3 : sdvs.size());
  FrameLabels labels = LabelFrame(s, 50, s.recording_actor, sdvs);
  RayCaster caster(s);
  std::vector<std::vector<int>> counts;
  for (int id : sdvs) counts.push_back(PointsPerActor(caster.CastFrame(id, 50, 2), s.actors.size()));
  AttachVisibility(labels, counts);
  int seen_by_other_only = 0, flagged = 0;
  for (const ObjectLabel& o : labels.objects) {
    EXPECT_GE(o.points_any, o.points_ego);
    EXPECT_EQ(o.points_ego, counts[0][static_cast<size_t>(o.actor)]);
    if (o.points_ego == 0 && o.points_any > 0) ++seen_by_other_only;
    flagged += o.is_sdv;
  }
  EXPECT_EQ(flagged, static_cast<int>(sdvs.size()) - 1);
  EXPECT_GT(seen_by_other_only, 0) << "other viewpoints reveal what the ego cannot see";
  const std::string json = LabelsToJson(labels);
  EXPECT_NE(json.find("\"points_ego\""), std::string::npos);
}

}  // namespace
}  // namespace v2v::sim
