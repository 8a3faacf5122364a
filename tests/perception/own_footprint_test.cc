// The receiver's own footprint: what lies on it is the receiver itself, and the decoder
// never turns it into a detection, a vote or a suppressor of a neighbour.
#include "perception/own_footprint.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "perception/targets.h"
#include "sim/labels.h"
#include "sim/scene.h"
#include "sim/sim_config.h"

namespace v2v::perception {
namespace {

const RotatedBox kOwn{Eigen::Vector2d::Zero(), 4.5, 1.9, 0.0};

TEST(OwnFootprintTest, OverlapOrCentreInsideIsTheReceiverAndNeighboursAreNot) {
  EXPECT_TRUE(OnOwnFootprint(kOwn, kOwn));
  EXPECT_TRUE(OnOwnFootprint(kOwn, RotatedBox{{1.5, 0.3}, 4.4, 1.8, 0.2}));      // a sender's shifted box of it
  EXPECT_TRUE(OnOwnFootprint(kOwn, RotatedBox{{0.5, 0.0}, 0.5, 0.5, 0.0}));      // tiny, centre inside
  EXPECT_TRUE(OnOwnFootprint(kOwn, RotatedBox{{0.0, 0.0}, 4.5, 1.9, M_PI}));     // heading flipped
  EXPECT_FALSE(OnOwnFootprint(kOwn, RotatedBox{{0.0, 3.5}, 4.5, 1.9, 0.0}));     // next lane
  EXPECT_FALSE(OnOwnFootprint(kOwn, RotatedBox{{5.5, 0.0}, 4.5, 1.9, 0.0}));     // the car ahead, 1 m gap
  EXPECT_FALSE(OnOwnFootprint(kOwn, RotatedBox{{-5.0, 0.0}, 4.5, 1.9, 0.0}));    // the car behind, touching
  EXPECT_FALSE(OnOwnFootprint(kOwn, RotatedBox{{40.0, 0.0}, 4.5, 1.9, 0.0}));
  EXPECT_FALSE(OnOwnFootprint(kOwn, RotatedBox{{NAN, 0.0}, 4.5, 1.9, 0.0}));

  std::vector<ScoredDetection> d(3);
  d[0].box = RotatedBox{{0.0, 3.5}, 4.5, 1.9, 0.0};
  d[1].box = kOwn;
  d[2].box = RotatedBox{{20.0, 0.0}, 4.5, 1.9, 0.0};
  const std::vector<ScoredDetection> kept = DropOnOwnFootprint(d, kOwn);
  ASSERT_EQ(kept.size(), 2u);
  EXPECT_DOUBLE_EQ(kept[0].box.center.y(), 3.5);
  EXPECT_DOUBLE_EQ(kept[1].box.center.x(), 20.0);
}

TEST(OwnFootprintTest, LabelsCarryTheEgoBoxAndNotTheEgo) {
  const sim::Scene scene = sim::GenerateScene(sim::SimConfig(), 300000);
  const int ego = scene.recording_actor;
  const sim::FrameLabels l = sim::LabelFrame(scene, 50, ego, {ego});
  const RotatedBox own = sim::OwnFootprint(scene, ego);
  EXPECT_DOUBLE_EQ(l.ego_box.length, scene.actors[static_cast<size_t>(ego)].shape.length);
  EXPECT_DOUBLE_EQ(l.ego_box.width, scene.actors[static_cast<size_t>(ego)].shape.width);
  EXPECT_DOUBLE_EQ(l.ego_box.center.norm(), 0.0);
  EXPECT_DOUBLE_EQ(own.length, l.ego_box.length);
  for (const sim::ObjectLabel& o : l.objects) {
    EXPECT_NE(o.actor, ego);
    EXPECT_FALSE(OnOwnFootprint(l.ego_box, o.box)) << "actor " << o.actor << " labelled on the ego";
  }
}

// One cell regresses the receiver itself, another a shifted box of it that overlaps the
// car just ahead (0.5 m gap), a third lies half on the receiver and half on that car: with
// the footprint the receiver is no detection, does not suppress the car and does not vote
// into its box.
TEST(OwnFootprintTest, DecodeDropsTheReceiverBeforeNmsAndVoting) {
  const BevGrid g;
  const size_t plane = static_cast<size_t>(g.OutRows()) * static_cast<size_t>(g.OutCols());
  std::vector<float> score(plane, 0.0f), box(plane * kBoxValues, 0.0f), forecast(plane * kForecastValues, 0.0f);
  // A box centred at (x, 0), 4.5 x 1.9, regressed by the output cell nearest (cell_x, 0).
  auto set = [&](double cell_x, double x, float s) {
    int r = 0, c = 0;
    for (int k = 0; k < g.OutRows(); ++k)
      if (std::abs(g.OutCellX(k) - cell_x) < std::abs(g.OutCellX(r) - cell_x)) r = k;
    for (int k = 0; k < g.OutCols(); ++k)
      if (std::abs(g.OutCellY(k)) < std::abs(g.OutCellY(c))) c = k;
    const size_t i = static_cast<size_t>(r) * static_cast<size_t>(g.OutCols()) + static_cast<size_t>(c);
    ASSERT_EQ(score[i], 0.0f) << "one box per cell";
    score[i] = s;
    const double v[kBoxValues] = {(x - g.OutCellX(r)) / g.OutCell(), -g.OutCellY(c) / g.OutCell(), std::log(4.5),
                                  std::log(1.9), 0.0, 1.0};
    for (int k = 0; k < kBoxValues; ++k) box[plane * static_cast<size_t>(k) + i] = static_cast<float>(v[k]);
  };
  set(-1.0, 0.0, 0.90f);  // the receiver
  set(3.0, 2.75, 0.95f);  // the receiver, shifted: IoU 0.24 with it, 0.33 with the car ahead
  set(1.0, 3.2, 0.30f);   // IoU 0.17 with the receiver, 0.43 with the car: it would vote
  set(5.0, 5.0, 0.60f);   // the car ahead
  DecodeOptions plain;
  plain.vote_iou = 0.4;
  plain.nms_iou = 0.1;
  DecodeOptions own = plain;
  own.own_footprint = kOwn;
  const std::vector<ScoredDetection> without = Decode(g, score.data(), box.data(), forecast.data(), plain);
  const std::vector<ScoredDetection> with = Decode(g, score.data(), box.data(), forecast.data(), own);
  ASSERT_FALSE(without.empty());
  EXPECT_TRUE(OnOwnFootprint(kOwn, without[0].box)) << "without the footprint the receiver is the top detection";
  for (const ScoredDetection& d : without) EXPECT_GT(std::abs(d.box.center.x() - 5.0), 1.0) << "and suppresses the car";
  ASSERT_EQ(with.size(), 1u) << "the car, once";
  EXPECT_NEAR(with[0].score, 0.60, 1e-6);
  EXPECT_NEAR(with[0].box.center.x(), 5.0, 1e-4) << "no candidate on the receiver voted";
}

}  // namespace
}  // namespace v2v::perception
