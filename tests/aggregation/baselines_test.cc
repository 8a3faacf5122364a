// The two V2V baselines put a known object where the poses say: Output Fusion's transform,
// delay model and NMS; LiDAR Fusion's merge of a sender's points into the receiver's BEV.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "aggregation/fusion_method.h"
#include "aggregation/output_fusion.h"
#include "aggregation/train/fusion_example.h"
#include "perception/own_footprint.h"
#include "runtime/pose6.h"

namespace v2v::aggregation {
namespace {

using perception::ScoredDetection;

ScoredDetection MovingCar(const Eigen::Vector2d& c, double heading, double speed, double score = 0.9) {
  ScoredDetection d;
  d.box.center = c;
  d.box.heading = heading;
  d.box.length = 4.5;
  d.box.width = 1.9;
  d.score = score;
  const Eigen::Vector2d dir(std::cos(heading), std::sin(heading));
  for (int w = 0; w < kNumWaypoints; ++w) d.forecast.waypoints[static_cast<size_t>(w)] = c + speed * 0.5 * (w + 1) * dir;
  return d;
}

// What stands in for the transport hands the receiver what a node would: the message
// stamped with the sender node's header, and a window frame placing the sender where the
// receiver believes it is.
TEST(FusionWindowTest, AsReceivedStampsTheMessageAndPlacesTheSender) {
  VehicleSweeps sender;
  sender.actor = 7;
  sender.start = SimTime::FromSeconds(1.5);
  sender.pose = Se2(10, 5, 0.3);
  const runtime::FrameHeader h = NodeHeader(sender, 12);
  EXPECT_EQ(h.sender_id, 7u);
  EXPECT_EQ(h.seq, 12u);
  EXPECT_EQ(h.sweep_start_ns, 1'500'000'000);
  EXPECT_NEAR(runtime::ToSe2(h.pose).heading(), 0.3, 1e-12);

  const Se2 receiver(2, 1, -0.2);
  runtime::AnyMessage slot;
  EXPECT_FALSE(AsReceived(runtime::OutgoingMessage(), h, receiver, &slot).has_value());  // nothing sent

  runtime::DetectionFrame d;
  d.detections.resize(3);
  const auto f = AsReceived(runtime::OutgoingMessage(d), h, receiver, &slot, 40'000'000);
  ASSERT_TRUE(f.has_value());
  const auto* held = std::get_if<runtime::DetectionFrame>(&slot);
  ASSERT_NE(held, nullptr);
  EXPECT_EQ(held->header.seq, 12u);
  EXPECT_EQ(held->detections.size(), 3u);
  EXPECT_EQ(f->message, &slot);
  EXPECT_EQ(f->sender, 7u);
  EXPECT_EQ(f->delta_t_ns, 40'000'000);
  const Se2 rel = runtime::ToSe2(f->relative_pose), want = receiver.inverse() * sender.pose;
  EXPECT_NEAR(rel.x(), want.x(), 1e-9);
  EXPECT_NEAR(rel.y(), want.y(), 1e-9);
  EXPECT_NEAR(rel.heading(), want.heading(), 1e-9);

  // Localised elsewhere than it reported: placed where the receiver believes, the header untouched.
  const runtime::Pose6 believed = runtime::ToPose6(Se2(11, 5, 0.3));
  const runtime::FusedFrame g = InWindow(h, &slot, receiver, 0, believed);
  EXPECT_NEAR(runtime::ToSe2(g.sender_pose).x(), 11, 1e-9);
  EXPECT_NEAR(runtime::ToSe2(g.relative_pose).x(), (receiver.inverse() * Se2(11, 5, 0.3)).x(), 1e-9);
  EXPECT_NEAR(runtime::ToSe2(held->header.pose).x(), 10, 1e-9);
}

TEST(OutputFusionTest, TransformPutsTheObjectWhereThePosesSay) {
  // Sender at (10, 5) facing +y; an object 5 m ahead of it, driving forward at 10 m/s.
  const Se2 T_k_i(10, 5, M_PI / 2);
  const ScoredDetection t = TransformDetection(MovingCar({5, 0}, 0, 10), T_k_i);
  EXPECT_NEAR(t.box.center.x(), 10, 1e-9);
  EXPECT_NEAR(t.box.center.y(), 10, 1e-9);
  EXPECT_NEAR(t.box.heading, M_PI / 2, 1e-9);
  EXPECT_NEAR(t.forecast.waypoints[5].y(), 10 + 30, 1e-9);  // 3 s at 10 m/s along +y
  EXPECT_NEAR(t.forecast.waypoints[5].x(), 10, 1e-9);
}

TEST(OutputFusionTest, DelayAdvancesAlongTheForecast) {
  const ScoredDetection a = AdvanceAlongForecast(MovingCar({0, 0}, 0, 10), 0.08);
  EXPECT_NEAR(a.box.center.x(), 0.8, 1e-9);
  EXPECT_NEAR(a.forecast.waypoints[0].x(), 5.8, 1e-9);
  EXPECT_NEAR(a.forecast.waypoints[5].x(), 30.8, 1e-9);  // extrapolated past 3 s
  // A turning object turns its box with its path.
  ScoredDetection turn = MovingCar({0, 0}, 0, 0);
  turn.forecast.waypoints[0] = {0, 4};
  for (int w = 1; w < kNumWaypoints; ++w) turn.forecast.waypoints[static_cast<size_t>(w)] = {0, 4.0 * (w + 1)};
  EXPECT_NEAR(AdvanceAlongForecast(turn, 0.25).box.center.y(), 2.0, 1e-9);
  EXPECT_NEAR(std::abs(AdvanceAlongForecast(turn, 0.25).box.heading), M_PI / 2, 1e-9);
  // A parked one stays.
  EXPECT_NEAR(AdvanceAlongForecast(MovingCar({3, 3}, 1.0, 0), 0.1).box.center.x(), 3, 1e-12);
}

TEST(OutputFusionTest, MergesSuppressesDuplicatesAndSkipsBadSenders) {
  const std::vector<ScoredDetection> own{MovingCar({20, 0}, 0, 0, 0.8)};
  // The sender, 10 m ahead of the receiver, sees the same car (at its (10, 0)) more
  // confidently, a second car the receiver misses, and one outside the receiver's region.
  SenderDetections s{{MovingCar({10.2, 0}, 0, 0, 0.95), MovingCar({30, 10}, 0, 0, 0.7), MovingCar({120, 0}, 0, 0, 0.9)}, Se2(10, 0, 0), 0.0};
  const double nan = std::numeric_limits<double>::quiet_NaN();
  SenderDetections bad{{MovingCar({0, 0}, 0, 0)}, Se2(nan, 0, 0), 0.0};
  SenderDetections late{{MovingCar({0, 0}, 0, 0)}, Se2(), 9.0};
  int skipped = 0;
  const std::vector<ScoredDetection> f = FuseOutputs(own, {s, bad, late}, OutputFusionOptions(), &skipped);
  ASSERT_EQ(f.size(), 2u);
  EXPECT_NEAR(f[0].box.center.x(), 20.2, 1e-9);  // the higher-scoring duplicate wins
  EXPECT_NEAR(f[0].score, 0.95, 1e-12);
  EXPECT_NEAR(f[1].box.center.x(), 40, 1e-9);
  EXPECT_NEAR(f[1].box.center.y(), 10, 1e-9);
  EXPECT_EQ(skipped, 2);
}

// A sender 12 m ahead, facing back, sees the receiver (at its (12, 0)) most confidently of
// all, and a shifted box of it that overlaps the car 0.5 m ahead of the receiver: with its
// footprint the receiver reaches neither the output nor NMS, so that car is kept.
TEST(OutputFusionTest, TheReceiverItselfIsDroppedBeforeNms) {
  const RotatedBox own_box{Eigen::Vector2d::Zero(), 4.5, 1.9, 0.0};
  const std::vector<ScoredDetection> own{MovingCar({5.0, 0}, 0, 0, 0.7), MovingCar({0.3, 0}, 0, 0, 0.2)};
  SenderDetections s{{MovingCar({12.0, 0}, M_PI, 0, 0.99), MovingCar({9.5, 0.2}, M_PI, 0, 0.97), MovingCar({12, 20}, 0, 0, 0.6)},
                     Se2(12, 0, M_PI), 0.0};
  const std::vector<ScoredDetection> plain = FuseOutputs(own, {s});
  ASSERT_FALSE(plain.empty());
  EXPECT_LT(plain[0].box.center.norm(), 0.1) << "without its footprint the receiver is the top box";
  OutputFusionOptions o;
  o.own_footprint = own_box;
  const std::vector<ScoredDetection> f = FuseOutputs(own, {s}, o);
  ASSERT_EQ(f.size(), 2u);
  EXPECT_NEAR(f[0].score, 0.7, 1e-12) << "the car ahead is kept: the receiver did not suppress it";
  EXPECT_NEAR(f[0].box.center.x(), 5.0, 1e-9);
  EXPECT_NEAR(f[1].box.center.y(), -20, 1e-9);
  for (const ScoredDetection& d : f) EXPECT_FALSE(perception::OnOwnFootprint(own_box, d.box));
}

TEST(OutputFusionTest, TheSendThresholdLeavesBoxesOutAndChangesNoneOfTheOthers) {
  const std::vector<ScoredDetection> d{MovingCar({5, 0}, 0, 3, 0.9), MovingCar({15, 0}, 0, 3, 0.3), MovingCar({25, 0}, 0, 3, 0.15)};
  EXPECT_EQ(OutputMessage(d, 0.1).size(), 3u) << "at the decoder's own threshold every decoded box is sent";
  EXPECT_EQ(OutputMessage(d, kOutputSendMinScore).size(), 1u) << "the default (chosen on val) sends the confident ones";
  const std::vector<ScoredDetection> sent = OutputMessage(d, 0.3);
  ASSERT_EQ(sent.size(), 2u);
  EXPECT_EQ(sent[1].box.center.x(), 15.0);
  EXPECT_EQ(sent[1].forecast.waypoints[5].x(), d[1].forecast.waypoints[5].x());
  EXPECT_TRUE(OutputMessage(d, 0.95).empty());
}

TEST(LidarFusionTest, SenderPointsLandInTheReceiversCell) {
  const perception::BevGrid g;
  VehicleSweeps receiver, sender;
  receiver.pose = Se2(100, 50, 0.3);
  receiver.sweeps.assign(static_cast<size_t>(g.past_sweeps), {});
  receiver.sweep_poses.assign(static_cast<size_t>(g.past_sweeps), receiver.pose);
  // The sender 20 m ahead of the receiver and turned left 90 degrees, one point 5 m ahead of it.
  const Se2 T_k_i(20, 0, M_PI / 2);
  sender.pose = receiver.pose * T_k_i;
  sender.sweeps.assign(static_cast<size_t>(g.past_sweeps), {});
  sender.sweeps[0].push_back({5.0f, 0.0f, 1.0f, 0.5f});
  // Its previous sweep was taken 1 m further back along its heading (its own odometry).
  sender.sweep_poses.assign(static_cast<size_t>(g.past_sweeps), sender.pose);
  sender.sweep_poses[1] = sender.pose * Se2(-1, 0, 0);
  sender.sweeps[1].push_back({6.0f, 0.0f, 1.0f, 0.5f});
  const std::vector<float> bev = VoxelizeMerged(g, receiver, {&sender}, {sender.pose});
  // Expected at receiver (20, 5): both sweeps saw the same world point.
  const int row = static_cast<int>(std::floor((20.0 - g.x_min) / g.cell_m));
  const int col = static_cast<int>(std::floor((5.0 - g.y_min) / g.cell_m));
  const size_t plane = static_cast<size_t>(g.Rows()) * static_cast<size_t>(g.Cols());
  auto sum_slot = [&](int t) {
    double s = 0;
    for (int k = 0; k < g.z_slices; ++k)
      for (size_t i = 0; i < plane; ++i) s += bev[static_cast<size_t>(t * g.z_slices + k) * plane + i];
    return s;
  };
  double at = 0;
  for (int t = 0; t < 2; ++t)
    for (int k = 0; k < g.z_slices; ++k)
      at += bev[static_cast<size_t>(t * g.z_slices + k) * plane + static_cast<size_t>(row) * static_cast<size_t>(g.Cols()) + static_cast<size_t>(col)];
  EXPECT_GT(at, 0);
  EXPECT_DOUBLE_EQ(at, sum_slot(0) + sum_slot(1));  // and nowhere else
  // With a wrong reported pose (2 m off), the point moves with it.
  const std::vector<float> off = VoxelizeMerged(g, receiver, {&sender}, {sender.pose * Se2(0, 0, 0) * Se2(2, 0, 0)});
  double at_off = 0;
  for (int k = 0; k < g.z_slices; ++k) at_off += off[static_cast<size_t>(k) * plane + static_cast<size_t>(row) * static_cast<size_t>(g.Cols()) + static_cast<size_t>(col)];
  EXPECT_EQ(at_off, 0);
}

}  // namespace
}  // namespace v2v::aggregation
