#include "perception/metrics.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "sim/labels.h"
#include "sim/scene.h"

namespace v2v::perception {
namespace {

RotatedBox Box(double x, double y, double l = 4.0, double w = 2.0, double h = 0.0) { return {Eigen::Vector2d(x, y), l, w, h}; }

Trajectory Straight(const Eigen::Vector2d& start, const Eigen::Vector2d& v) {
  Trajectory t;
  for (int i = 0; i < kNumWaypoints; ++i) t.waypoints[static_cast<size_t>(i)] = start + v * (0.5 * (i + 1));
  return t;
}

GroundTruthObject Gt(double x, double y) { return {Box(x, y), Straight({x, y}, {0, 0})}; }
ScoredDetection Det(double x, double y, double score) { return {Box(x, y), score, Straight({x, y}, {0, 0})}; }

TEST(MetricsTest, PerfectDetectionsGiveApOne) {
  std::vector<EvalFrame> frames = {{"a", {Gt(0, 0), Gt(10, 0)}, {Det(0, 0, 0.9), Det(10, 0, 0.8)}}};
  EXPECT_DOUBLE_EQ(AveragePrecision(frames, 0.5).ap, 1.0);
  EXPECT_DOUBLE_EQ(AveragePrecision(frames, 0.7).ap, 1.0);
}

// Hand computed: order 0.9 TP, 0.8 FP, 0.3 TP over 2 objects -> points (0.5, 1), (0.5, 0.5),
// (1, 2/3); envelope 1, 2/3, 2/3 -> AP = 0.5 * 1 + 0.5 * 2/3.
TEST(MetricsTest, DetectionsAreSortedGloballyAcrossFrames) {
  std::vector<EvalFrame> frames = {{"a", {Gt(0, 0)}, {Det(0, 0, 0.9)}},
                                   {"b", {Gt(0, 0)}, {Det(30, 0, 0.8), Det(0, 0, 0.3)}}};
  const ApResult r = AveragePrecision(frames, 0.5);
  EXPECT_NEAR(r.ap, 0.5 + 0.5 * 2.0 / 3.0, 1e-12);
  ASSERT_EQ(r.curve.precision.size(), 3u);
  EXPECT_NEAR(r.curve.precision[1], 0.5, 1e-12);
  // Per-frame sorting would have scored frame b's TP before its FP and given AP 1.
}

// The all-point envelope: precision 1, 0.5, 0.667, 0.5, 0.6 at recalls .2,.2,.4,.4,.6 of 5
// objects: envelope 1, .667, .667, .6, .6 -> AP = .2 * 1 + .2 * .667 + .2 * .6.
TEST(MetricsTest, AllPointInterpolatedEnvelope) {
  std::vector<EvalFrame> frames = {{"a",
                                    {Gt(0, 0), Gt(10, 0), Gt(20, 0), Gt(30, 0), Gt(40, 0)},
                                    {Det(0, 0, 0.9), Det(100, 0, 0.8), Det(10, 0, 0.7), Det(100, 50, 0.6),
                                     Det(20, 0, 0.5)}}};
  EXPECT_NEAR(AveragePrecision(frames, 0.5).ap, 0.2 + 0.2 * 2.0 / 3.0 + 0.2 * 0.6, 1e-12);
}

TEST(MetricsTest, EachGroundTruthIsMatchedOnceAndIouThresholdsDiffer) {
  // Two detections on one object: the second is a false positive.
  std::vector<EvalFrame> dup = {{"a", {Gt(0, 0)}, {Det(0, 0, 0.9), Det(0.1, 0, 0.8)}}};
  EXPECT_NEAR(AveragePrecision(dup, 0.5).ap, 1.0, 1e-12);  // envelope keeps precision 1 at recall 1
  EXPECT_EQ(AveragePrecision(dup, 0.5).curve.precision[1], 0.5);
  // Shifted by 0.8 m along a 4 m box: IoU = 3.2 / 4.8 = 0.667: a hit at 0.5, a miss at 0.7.
  std::vector<EvalFrame> shifted = {{"a", {Gt(0, 0)}, {Det(0.8, 0, 0.9)}}};
  EXPECT_NEAR(AveragePrecision(shifted, 0.5).ap, 1.0, 1e-12);
  EXPECT_NEAR(AveragePrecision(shifted, 0.7).ap, 0.0, 1e-12);
  // Rotated boxes: a 4x2 box turned 90 degrees over the same centre has IoU 4/12.
  std::vector<EvalFrame> rotated = {{"a", {Gt(0, 0)}, {{Box(0, 0, 4, 2, kPi / 2), 0.9, Straight({0, 0}, {0, 0})}}}};
  EXPECT_NEAR(AveragePrecision(rotated, 0.3).ap, 1.0, 1e-12);
  EXPECT_NEAR(AveragePrecision(rotated, 0.5).ap, 0.0, 1e-12);
}

TEST(MetricsTest, L2AtTheRecallNinetyOperatingPoint) {
  // 10 objects; detections with descending scores, all true positives, forecast off by
  // 0.5 m (1 s), 1.0 m (2 s), 1.5 m (3 s) laterally. Recall 0.9 is reached at the 9th.
  EvalFrame f{"a", {}, {}};
  for (int i = 0; i < 10; ++i) {
    const Eigen::Vector2d c(10.0 * i, 0);
    f.ground_truth.push_back({Box(c.x(), 0), Straight(c, {2, 0})});
    ScoredDetection d{Box(c.x(), 0), 1.0 - 0.05 * i, Straight(c, {2, 0})};
    for (int w = 0; w < kNumWaypoints; ++w) d.forecast.waypoints[static_cast<size_t>(w)].y() += 0.25 * (w + 1);
    f.detections.push_back(d);
  }
  const ForecastResult r = EvaluateForecast({f});
  EXPECT_EQ(r.detections_at_operating_point, 9);
  EXPECT_EQ(r.true_positives, 9);
  EXPECT_NEAR(r.recall, 0.9, 1e-12);
  EXPECT_NEAR(r.score_threshold, 0.6, 1e-12);
  EXPECT_NEAR(r.l2_1s, 0.5, 1e-12);
  EXPECT_NEAR(r.l2_2s, 1.0, 1e-12);
  EXPECT_NEAR(r.l2_3s, 1.5, 1e-12);
  EXPECT_NEAR(r.tcr_percent, 0.0, 1e-12);
}

TEST(MetricsTest, HighestRecallWhenNinetyIsNotReached) {
  std::vector<EvalFrame> frames = {{"a", {Gt(0, 0), Gt(10, 0), Gt(20, 0)}, {Det(0, 0, 0.9), Det(50, 0, 0.5)}}};
  const ForecastResult r = EvaluateForecast(frames);
  EXPECT_EQ(r.detections_at_operating_point, 1);
  EXPECT_NEAR(r.recall, 1.0 / 3.0, 1e-12);
}

TEST(MetricsTest, TcrCountsDetectionsWhoseForecastsCollide) {
  // Two cars 20 m apart driving at each other at 10 m/s meet after 1 s; a third parked far away.
  EvalFrame f{"a", {}, {}};
  f.detections.push_back({Box(-10, 0), 0.9, Straight({-10, 0}, {10, 0})});
  f.detections.push_back({Box(10, 0, 4, 2, kPi), 0.8, Straight({10, 0}, {-10, 0})});
  f.detections.push_back({Box(50, 50), 0.7, Straight({50, 50}, {0, 0})});
  for (const auto& d : f.detections) f.ground_truth.push_back({d.box, d.forecast});
  const ForecastResult r = EvaluateForecast({f}, 0.9, 0.01);
  EXPECT_NEAR(r.tcr_percent, 200.0 / 3.0, 1e-9);
  EXPECT_NEAR(ForecastBox(f.detections[1].box, f.detections[1].forecast, 0).heading, kPi, 1e-9)
      << "a car driving backwards along its own axis keeps its heading sense";
}

// V2V-Sim ground truth scored as if it were a perfect detector: AP 1, l2 0 and — since
// traffic is collision-free — TCR 0.
TEST(MetricsTest, GroundTruthScoresPerfectlyWithZeroTcr) {
  const sim::SimConfig c;
  std::vector<EvalFrame> frames;
  for (uint64_t seed : {300000u, 300001u}) {
    const sim::Scene s = sim::GenerateScene(c, seed);
    for (int frame = 5; frame < 250; frame += 40) {
      const sim::FrameLabels l = sim::LabelFrame(s, frame, s.recording_actor, {s.recording_actor});
      EvalFrame f{std::to_string(seed) + "/" + std::to_string(frame), {}, {}};
      for (const auto& o : l.objects) {
        f.ground_truth.push_back({o.box, o.future});
        f.detections.push_back({o.box, 1.0, o.future});
      }
      frames.push_back(f);
    }
  }
  const Metrics m = Evaluate(frames);
  EXPECT_GT(m.ap50.num_ground_truth, 100);
  EXPECT_NEAR(m.ap50.ap, 1.0, 1e-12);
  EXPECT_NEAR(m.ap70.ap, 1.0, 1e-12);
  EXPECT_NEAR(m.forecast.l2_3s, 0.0, 1e-12);
  EXPECT_EQ(m.forecast.tcr_percent, 0.0);
}

// The JSON's PR curve is at plot resolution: a split's ~10^5 ranked detections are thinned to
// at most 501 points that keep the first and the last (highest recall) and record the count.
TEST(MetricsTest, TheJsonCurveIsThinnedAndKeepsItsEnds) {
  EvalFrame f{"a", {}, {}};
  for (int i = 0; i < 3000; ++i) {
    f.ground_truth.push_back(Gt(10.0 * i, 0));
    f.detections.push_back(Det(10.0 * i, i % 3 == 0 ? 5 : 0, 1.0 - 1e-4 * i));  // every third misses
  }
  const Metrics m = Evaluate({f});
  ASSERT_EQ(m.ap50.curve.recall.size(), 3000u);
  const nlohmann::json j = nlohmann::json::parse(MetricsToJson(m));
  const auto& c = j["pr_curve_iou50"];
  EXPECT_EQ(c["points_of"].get<size_t>(), 3000u);
  ASSERT_LE(c["recall"].size(), 501u);
  ASSERT_EQ(c["recall"].size(), c["precision"].size());
  EXPECT_DOUBLE_EQ(c["recall"].front().get<double>(), m.ap50.curve.recall.front());
  EXPECT_DOUBLE_EQ(c["recall"].back().get<double>(), m.ap50.curve.recall.back());
  EXPECT_DOUBLE_EQ(c["precision"].back().get<double>(), m.ap50.curve.precision.back());
}

TEST(MetricsTest, ScoringFilesRoundTripAndBadFilesAreClearErrors) {
  const std::string dir = ::testing::TempDir(), pid = std::to_string(::getpid());
  const std::string gt = dir + "gt_" + pid + ".json", det = dir + "det_" + pid + ".json";
  std::ofstream(gt) << R"({"frames": [{"id": "f1", "objects": [{"x": 0, "y": 0, "length": 4, "width": 2, "heading": 0}]},
                                      {"id": "f2", "objects": []}]})";
  std::ofstream(det) << R"({"frames": [{"id": "f1", "detections": [{"x": 0.1, "y": 0, "length": 4, "width": 2, "heading": 0,
      "score": 0.7, "future": [[1,0],[2,0],[3,0],[4,0],[5,0],[6,0]]}]}]})";
  auto frames = LoadScoringFiles(gt, det);
  ASSERT_TRUE(frames.ok()) << frames.status();
  ASSERT_EQ(frames->size(), 2u);
  EXPECT_NEAR(Evaluate(*frames).ap50.ap, 1.0, 1e-12);
  std::ofstream(det) << R"({"frames": [{"id": "f9", "detections": []}]})";
  EXPECT_NE(LoadScoringFiles(gt, det).status().message().find("frame 'f9' is not in the ground truth"), std::string::npos);
  std::ofstream(det) << R"({"frames": [{"id": "f1", "detections": [{"x": 0, "y": 0, "length": 4, "width": 2, "heading": 0}]}]})";
  EXPECT_NE(LoadScoringFiles(gt, det).status().message().find("missing finite 'score'"), std::string::npos);
  std::ofstream(det) << "[1, 2";
  EXPECT_EQ(LoadScoringFiles(gt, det).status().code(), StatusCode::kDataLoss);
  std::remove(gt.c_str());
  std::remove(det.c_str());
}

TEST(MetricsTest, AScoringDumpOfSeveralMethodsScoresBackToTheirMetrics) {
  const std::string dir = ::testing::TempDir() + "dump_" + std::to_string(::getpid());
  const std::vector<EvalFrame> good = {{"a", {Gt(0, 0), Gt(10, 0)}, {Det(0, 0, 0.9), Det(10, 0, 0.8)}}};
  const std::vector<EvalFrame> half = {{"a", {Gt(0, 0), Gt(10, 0)}, {Det(0, 0, 0.9), Det(40, 0, 0.8)}}};
  ASSERT_TRUE(WriteScoringDump(dir, {{"good", &good}, {"half", &half}}).ok());
  for (const auto& [name, frames] : {std::make_pair("good", &good), std::make_pair("half", &half)}) {
    auto back = LoadScoringFiles(dir + "/gt.json", dir + "/" + name + "_det.json");
    ASSERT_TRUE(back.ok()) << back.status();
    EXPECT_NEAR(Evaluate(*back).ap50.ap, Evaluate(*frames).ap50.ap, 1e-9) << name;
  }
  EXPECT_FALSE(WriteScoringDump("/proc/no/such/dir", {{"good", &good}}).ok());
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace v2v::perception
