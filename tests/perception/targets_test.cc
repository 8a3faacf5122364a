// Decode's box voting: a kept detection becomes the score-weighted mean of the candidates
// that overlap it, and nothing else changes.
#include "perception/targets.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace v2v::perception {
namespace {

// Head outputs written cell by cell: a box (centre, size, heading) and a constant-velocity
// forecast at a given score.
struct Planes {
  explicit Planes(const BevGrid& grid) : g(grid), plane(static_cast<size_t>(g.OutRows()) * static_cast<size_t>(g.OutCols())) {
    score.assign(plane, 0.0f);
    box.assign(plane * kBoxValues, 0.0f);
    forecast.assign(plane * kForecastValues, 0.0f);
  }
  void Set(int r, int c, float s, const Eigen::Vector2d& centre, double length, double width, double heading, const Eigen::Vector2d& velocity) {
    const size_t i = static_cast<size_t>(r) * static_cast<size_t>(g.OutCols()) + static_cast<size_t>(c);
    score[i] = s;
    const double vals[kBoxValues] = {(centre.x() - g.OutCellX(r)) / g.OutCell(), (centre.y() - g.OutCellY(c)) / g.OutCell(),
                                     std::log(length), std::log(width), std::sin(heading), std::cos(heading)};
    for (int k = 0; k < kBoxValues; ++k) box[plane * static_cast<size_t>(k) + i] = static_cast<float>(vals[k]);
    for (int w = 0; w < kNumWaypoints; ++w) {
      const Eigen::Vector2d d = velocity * 0.5 * (w + 1) / kWaypointScale;
      forecast[plane * static_cast<size_t>(2 * w) + i] = static_cast<float>(d.x());
      forecast[plane * static_cast<size_t>(2 * w + 1) + i] = static_cast<float>(d.y());
    }
  }
  std::vector<ScoredDetection> Decode(double vote_iou) const {
    DecodeOptions o;
    o.vote_iou = vote_iou;
    return perception::Decode(g, score.data(), box.data(), forecast.data(), o);
  }
  const BevGrid& g;
  size_t plane;
  std::vector<float> score, box, forecast;
};

TEST(BoxVotingTest, KeptBoxIsTheScoreWeightedMeanOfItsOverlappingCandidates) {
  const BevGrid g;
  Planes p(g);
  const int r = g.OutRows() / 2, c = g.OutCols() / 2;
  const Eigen::Vector2d o(g.OutCellX(r), g.OutCellY(c));
  p.Set(r, c, 0.8f, o + Eigen::Vector2d(0.4, 0.0), 4.4, 1.8, 0.10, {8, 0});
  p.Set(r + 1, c, 0.6f, o + Eigen::Vector2d(-0.2, 0.1), 4.8, 2.0, 0.00, {10, 0});
  p.Set(r, c + 1, 0.2f, o + Eigen::Vector2d(0.0, -0.2), 4.6, 1.9, -0.10, {6, 0});
  // Overlaps too, but points the other way: a flipped regression must not drag the mean.
  p.Set(r - 1, c, 0.15f, o + Eigen::Vector2d(1.0, 0.0), 4.6, 1.9, M_PI, {-9, 0});
  // Another object 30 m away: its own detection, untouched by the first one's candidates.
  const int r2 = r + 15;
  const Eigen::Vector2d o2(g.OutCellX(r2), g.OutCellY(c));
  p.Set(r2, c, 0.5f, o2 + Eigen::Vector2d(0.3, 0.3), 4.5, 1.9, 1.0, {0, 5});

  const std::vector<ScoredDetection> plain = p.Decode(0.0);
  const std::vector<ScoredDetection> voted = p.Decode(0.3);
  ASSERT_EQ(plain.size(), 2u);
  ASSERT_EQ(voted.size(), 2u);

  // Without voting the kept box is the best-scored cell's.
  EXPECT_NEAR((plain[0].box.center - (o + Eigen::Vector2d(0.4, 0.0))).norm(), 0.0, 1e-4);
  EXPECT_NEAR(plain[0].box.length, 4.4, 1e-4);

  // With it: the mean of the three aligned cells, weights 0.8 / 0.6 / 0.2; the score stays 0.8.
  const double w = 0.8 + 0.6 + 0.2;
  const Eigen::Vector2d centre = o + (0.8 * Eigen::Vector2d(0.4, 0.0) + 0.6 * Eigen::Vector2d(-0.2, 0.1) + 0.2 * Eigen::Vector2d(0.0, -0.2)) / w;
  EXPECT_NEAR((voted[0].box.center - centre).norm(), 0.0, 1e-4);
  EXPECT_NEAR(voted[0].box.length, std::exp((0.8 * std::log(4.4) + 0.6 * std::log(4.8) + 0.2 * std::log(4.6)) / w), 1e-4);
  EXPECT_NEAR(voted[0].box.width, std::exp((0.8 * std::log(1.8) + 0.6 * std::log(2.0) + 0.2 * std::log(1.9)) / w), 1e-4);
  const double heading = std::atan2(0.8 * std::sin(0.1) + 0.2 * std::sin(-0.1), 0.8 * std::cos(0.1) + 0.6 + 0.2 * std::cos(-0.1));
  EXPECT_NEAR(voted[0].box.heading, heading, 1e-5);
  EXPECT_FLOAT_EQ(static_cast<float>(voted[0].score), 0.8f);
  // Forecasts: the mean offset, from the voted centre. At 3 s: (0.8·24 + 0.6·30 + 0.2·18) / w.
  const Eigen::Vector2d at3 = voted[0].forecast.waypoints[kNumWaypoints - 1] - voted[0].box.center;
  EXPECT_NEAR(at3.x(), (0.8 * 24 + 0.6 * 30 + 0.2 * 18) / w, 1e-3);
  EXPECT_NEAR(at3.y(), 0.0, 1e-3);

  // The lone object is the same either way.
  EXPECT_NEAR((voted[1].box.center - plain[1].box.center).norm(), 0.0, 1e-9);
  EXPECT_NEAR(voted[1].box.heading, plain[1].box.heading, 1e-9);
}

TEST(BoxVotingTest, NonFiniteCandidatesDoNotVote) {
  const BevGrid g;
  Planes p(g);
  const int r = g.OutRows() / 2, c = g.OutCols() / 2;
  const Eigen::Vector2d o(g.OutCellX(r), g.OutCellY(c));
  p.Set(r, c, 0.8f, o, 4.5, 1.9, 0.0, {8, 0});
  p.Set(r + 1, c, 0.6f, o + Eigen::Vector2d(0.2, 0.0), 4.5, 1.9, 0.0, {8, 0});
  p.Set(r, c + 1, 0.5f, o, 4.5, 1.9, 0.0, {8, 0});
  const size_t i1 = static_cast<size_t>(r + 1) * static_cast<size_t>(g.OutCols()) + static_cast<size_t>(c);
  const size_t i2 = static_cast<size_t>(r) * static_cast<size_t>(g.OutCols()) + static_cast<size_t>(c + 1);
  p.box[p.plane * 2 + i1] = std::numeric_limits<float>::quiet_NaN();       // log length
  p.forecast[p.plane * 3 + i2] = std::numeric_limits<float>::infinity();  // a waypoint
  const std::vector<ScoredDetection> d = p.Decode(0.4);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_NEAR((d[0].box.center - o).norm(), 0.0, 1e-4) << "the non-finite cells are no detections and do not vote";
  for (const Eigen::Vector2d& w : d[0].forecast.waypoints) EXPECT_TRUE(w.allFinite());
  EXPECT_TRUE(std::isfinite(d[0].box.length));
}

TEST(BoxVotingTest, ExactTargetsStillDecodeExactly) {
  // Every positive cell of MakeTargets regresses the same box, so their mean is that box.
  const BevGrid g;
  GroundTruthObject bus{{Eigen::Vector2d(20.3, 5.1), 12.0, 2.6, 0.7}, {}};
  for (int w = 0; w < kNumWaypoints; ++w) bus.forecast.waypoints[static_cast<size_t>(w)] = bus.box.center + Eigen::Vector2d(w, -w);
  const CellTargets t = MakeTargets(g, {bus});
  ASSERT_GT(t.positives, 3);
  const auto dets = Decode(g, t.cls.data(), t.box.data(), t.forecast.data());
  ASSERT_EQ(dets.size(), 1u);
  EXPECT_NEAR(IoU(dets[0].box, bus.box), 1.0, 1e-4);
  EXPECT_NEAR((dets[0].forecast.waypoints[5] - bus.forecast.waypoints[5]).norm(), 0.0, 1e-4);
}

}  // namespace
}  // namespace v2v::perception
