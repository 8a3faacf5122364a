// The paired bootstrap scores each resample as Evaluate does, and its intervals say what
// they should: nothing between a method and itself, a clear gap for a method better on
// every frame, a straddle of 0 for one that is better on half the frames and worse on the
// other half.
#include "perception/paired_bootstrap.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

namespace v2v::perception {
namespace {

GroundTruthObject Car(double x, double y) {
  GroundTruthObject g;
  g.box = RotatedBox{{x, y}, 4.5, 1.9, 0.0};
  for (int w = 0; w < kNumWaypoints; ++w) g.forecast.waypoints[static_cast<size_t>(w)] = {x + 5.0 * (w + 1), y};
  return g;
}

ScoredDetection Det(const GroundTruthObject& g, double score, double shift, double forecast_error) {
  ScoredDetection d;
  d.box = g.box;
  d.box.center.x() += shift;
  d.score = score;
  d.forecast = g.forecast;
  for (auto& w : d.forecast.waypoints) w.y() += forecast_error;
  return d;
}

// 60 frames of 6 cars; `quality(f)` in [0, 1] says how well a method does on frame f.
std::vector<EvalFrame> Frames(double (*quality)(int)) {
  std::vector<EvalFrame> out;
  for (int f = 0; f < 60; ++f) {
    EvalFrame fr{"s/" + std::to_string(f), {}, {}};
    for (int k = 0; k < 6; ++k) fr.ground_truth.push_back(Car(10.0 * k, 3.0 * (f % 4)));
    const double q = quality(f);
    for (int k = 0; k < 6; ++k) {
      const double jitter = 0.01 * ((f * 7 + k * 13) % 11);
      if (k < 2 + static_cast<int>(4 * q)) fr.detections.push_back(Det(fr.ground_truth[static_cast<size_t>(k)], 0.5 + 0.4 * q - jitter, k % 2 ? 0.9 * (1 - q) : 0.0, 1 - q));
    }
    fr.detections.push_back(Det(Car(200, 30), 0.3 + 0.4 * (1 - q), 0, 0));  // a false positive
    out.push_back(std::move(fr));
  }
  return out;
}

double Good(int) { return 0.9; }
double Poor(int f) { return 0.3 + 0.01 * (f % 5); }
double Alternating(int f) { return f % 2 ? 0.95 : 0.25; }
double AlternatingFlipped(int f) { return f % 2 ? 0.25 : 0.95; }

const PairedDifference& Get(const std::vector<PairedDifference>& v, const std::string& metric) {
  for (const PairedDifference& d : v)
    if (d.metric == metric) return d;
  ADD_FAILURE() << "no " << metric;
  return v.front();
}

TEST(PairedBootstrapTest, ObservedDifferencesAreEvaluatesOwn) {
  const std::vector<EvalFrame> a = Frames(Good), b = Frames(Poor);
  auto r = PairedBootstrap({{"a", &a}, {"b", &b}}, {{"a", "b"}}, {50, 1});
  ASSERT_TRUE(r.ok()) << r.status().message();
  ASSERT_EQ(r->size(), 3u);
  const Metrics ma = Evaluate(a), mb = Evaluate(b);
  EXPECT_NEAR(Get(*r, "ap50").observed, 100 * (ma.ap50.ap - mb.ap50.ap), 1e-9);
  EXPECT_NEAR(Get(*r, "ap70").observed, 100 * (ma.ap70.ap - mb.ap70.ap), 1e-9);
  EXPECT_NEAR(Get(*r, "l2_3s").observed, ma.forecast.l2_3s - mb.forecast.l2_3s, 1e-9);
  EXPECT_GT(Get(*r, "ap70").observed, 10.0) << "the fixture must separate the methods";
}

TEST(PairedBootstrapTest, IntervalsSayTieOrGap) {
  const std::vector<EvalFrame> good = Frames(Good), poor = Frames(Poor), alt = Frames(Alternating), flip = Frames(AlternatingFlipped);
  auto r = PairedBootstrap({{"good", &good}, {"poor", &poor}, {"alt", &alt}, {"flip", &flip}},
                           {{"good", "good"}, {"good", "poor"}, {"alt", "flip"}});
  ASSERT_TRUE(r.ok()) << r.status().message();
  ASSERT_EQ(r->size(), 9u);
  for (int i = 0; i < 3; ++i) {  // a method against itself: exactly 0
    EXPECT_EQ((*r)[static_cast<size_t>(i)].ci95_lo, 0.0);
    EXPECT_EQ((*r)[static_cast<size_t>(i)].ci95_hi, 0.0);
    EXPECT_FALSE(Separated((*r)[static_cast<size_t>(i)]));
  }
  for (int i = 3; i < 5; ++i) {  // better on every frame: AP gap above 0
    const PairedDifference& d = (*r)[static_cast<size_t>(i)];
    EXPECT_TRUE(Separated(d)) << d.metric;
    EXPECT_GT(d.ci95_lo, 0.0) << d.metric;
    EXPECT_LE(d.ci95_lo, d.observed);
    EXPECT_GE(d.ci95_hi, d.observed);
  }
  EXPECT_LT((*r)[5].ci95_hi, 0.0) << "lower forecast error: the l2 difference is negative";
  for (int i = 6; i < 9; ++i) {  // the same frames' qualities, swapped: a tie
    const PairedDifference& d = (*r)[static_cast<size_t>(i)];
    EXPECT_LT(d.ci95_lo, 0.0) << d.metric;
    EXPECT_GT(d.ci95_hi, 0.0) << d.metric;
  }
}

TEST(PairedBootstrapTest, SeededAndChecked) {
  const std::vector<EvalFrame> a = Frames(Alternating), b = Frames(Poor);
  auto x = PairedBootstrap({{"a", &a}, {"b", &b}}, {{"a", "b"}}, {200, 5});
  auto y = PairedBootstrap({{"a", &a}, {"b", &b}}, {{"a", "b"}}, {200, 5});
  auto z = PairedBootstrap({{"a", &a}, {"b", &b}}, {{"a", "b"}}, {200, 6});
  ASSERT_TRUE(x.ok() && y.ok() && z.ok());
  EXPECT_EQ((*x)[1].ci95_lo, (*y)[1].ci95_lo);
  EXPECT_EQ((*x)[1].mean, (*y)[1].mean);
  EXPECT_NE((*x)[1].mean, (*z)[1].mean);

  std::vector<EvalFrame> shuffled = b;
  std::swap(shuffled[3], shuffled[4]);
  EXPECT_FALSE(PairedBootstrap({{"a", &a}, {"b", &shuffled}}, {{"a", "b"}}).ok()) << "frames must pair up";
  std::vector<EvalFrame> shorter(b.begin(), b.end() - 1);
  EXPECT_FALSE(PairedBootstrap({{"a", &a}, {"b", &shorter}}, {{"a", "b"}}).ok());
  EXPECT_FALSE(PairedBootstrap({{"a", &a}, {"b", &b}}, {{"a", "c"}}).ok());
  EXPECT_FALSE(PairedBootstrap({{"a", &a}, {"b", &b}}, {{"a", "b"}}, {0, 1}).ok());
}

}  // namespace
}  // namespace v2v::perception
