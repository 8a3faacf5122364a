// The DDS-fed sensor (runtime/node/dds_sensor_source.h): a driver's PointCloud2 and a
// localiser's Odometry, published by another participant (either vendor), become sweeps with
// their points and interpolated poses; bad samples are counted by reason and change nothing.
#include "runtime/node/dds_sensor_source.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <thread>

namespace v2v::runtime {
namespace {

struct VendorPair {
  Vendor writer, source;
};

std::string PairName(const ::testing::TestParamInfo<VendorPair>& p) {
  return std::string(VendorName(p.param.writer)) + "_to_" + VendorName(p.param.source);
}

bool WaitUntil(const std::function<bool()>& pred, double seconds = 15.0) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return pred();
}

ros2::PointCloud2 Cloud(int64_t stamp_ns, int n, float shift) {
  ros2::PointCloud2 c;
  c.header = {ros2::TimeFromNs(stamp_ns), "base_link"};
  c.width = static_cast<uint32_t>(n);
  c.fields = {{"x", 0, ros2::kFloat32, 1}, {"y", 4, ros2::kFloat32, 1}, {"z", 8, ros2::kFloat32, 1},
              {"intensity", 12, ros2::kFloat32, 1}};
  c.point_step = 16, c.row_step = 16 * c.width;
  c.data.resize(c.row_step);
  for (int i = 0; i < n; ++i) {
    const SensorPoint p{shift + static_cast<float>(i), -0.5f * static_cast<float>(i), 0.25f, 0.5f};
    std::memcpy(&c.data[16 * static_cast<size_t>(i)], &p, 16);
  }
  return c;
}

ros2::Odometry Odom(int64_t stamp_ns, double x, double yaw) {
  ros2::Odometry o;
  o.header = {ros2::TimeFromNs(stamp_ns), "map"};
  o.child_frame_id = "base_link";
  o.pose = {{x, 2.0, 0}, {0, 0, std::sin(yaw / 2), std::cos(yaw / 2)}};
  return o;
}

class DdsSensorSourceTest : public ::testing::TestWithParam<VendorPair> {};

TEST_P(DdsSensorSourceTest, CloudsAndPosesBecomeSweepsAndBadSamplesAreCounted) {
  const std::string ns = "/v2v_sensor_" + std::to_string(::getpid()) + "_" + std::to_string(static_cast<int>(GetParam().writer));
  DdsSensorOptions o;
  o.vendor = GetParam().source;
  o.cloud_topic = ns + "/points";
  o.odometry_topic = ns + "/odom";
  o.footprint = RotatedBox{Eigen::Vector2d::Zero(), 4.5, 1.9, 0};
  auto source = DdsSensorSource::Create(o);
  ASSERT_TRUE(source.ok()) << source.status();
  auto t = CreateTransport(GetParam().writer);
  ASSERT_TRUE(t.ok());
  QosProfile q = QosProfileByName("reliable_stream").value();  // a reliable driver: a best-effort reader matches
  q.history_depth = 16;
  auto clouds = (*t)->CreateWriter(TopicKind::kRos2PointCloud2, DdsTopicOfRos2(o.cloud_topic), q);
  auto odom = (*t)->CreateWriter(TopicKind::kRos2Odometry, DdsTopicOfRos2(o.odometry_topic), q);
  ASSERT_TRUE(clouds.ok() && odom.ok());
  ASSERT_TRUE((*source)->Poll().ok());  // subscribes
  ASSERT_TRUE(WaitUntil([&] { return (*source)->Matched() && (*clouds)->GetStatus().matched > 0 && (*odom)->GetStatus().matched > 0; }));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // as in transport_test: let discovery settle

  const int64_t t0 = 1'000'000'000;
  // Poses every 50 ms along x at 10 m/s, turning; one NaN pose and one from the past among them.
  for (int k = 0; k <= 6; ++k) {
    ASSERT_TRUE((*odom)->Publish(Odom(t0 + 50'000'000LL * k, 0.5 * k, 0.1 * k)).ok());
    if (k == 2) {
      ros2::Odometry bad = Odom(t0 + 50'000'000LL * k + 1, std::nan(""), 0);
      ASSERT_TRUE((*odom)->Publish(bad).ok());
      ASSERT_TRUE((*odom)->Publish(Odom(t0, 0, 0)).ok());  // stamp out of order
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  // Clouds at t0 + 25 ms and +125 ms (between poses), one with x as float64, one repeated stamp.
  const int64_t s0 = t0 + 25'000'000, s1 = t0 + 125'000'000;
  ASSERT_TRUE((*clouds)->Publish(Cloud(s0, 100, 0)).ok());
  ros2::PointCloud2 wrong = Cloud(s0 + 50'000'000, 100, 0);
  wrong.fields[0].datatype = ros2::kFloat64;
  ASSERT_TRUE((*clouds)->Publish(wrong).ok());
  ASSERT_TRUE((*clouds)->Publish(Cloud(s1, 120, 7)).ok());
  ASSERT_TRUE((*clouds)->Publish(Cloud(s1, 120, 9)).ok());  // same stamp again

  std::vector<SweepSlot> slots;
  ASSERT_TRUE(WaitUntil([&] {
    auto fresh = (*source)->Poll();
    EXPECT_TRUE(fresh.ok());
    if (fresh.ok()) slots.insert(slots.end(), fresh->begin(), fresh->end());
    const auto& c = (*source)->counters();
    return slots.size() >= 2 && c.poses >= 7 && c.rejected[static_cast<size_t>(SensorInputReject::kOutOfOrder)] >= 2;
  })) << "slots " << slots.size() << ", poses " << (*source)->counters().poses;
  ASSERT_EQ(slots.size(), 2u);
  EXPECT_EQ(slots[0].frame, 0);
  EXPECT_EQ(slots[0].start_ns, s0);
  EXPECT_EQ(slots[1].frame, 1) << "one period after the first";
  EXPECT_EQ(slots[1].start_ns, s1);
  EXPECT_EQ((*source)->Schedule().size(), 2u);

  auto sweep = (*source)->Sweep(s1);
  ASSERT_TRUE(sweep.ok());
  ASSERT_EQ(sweep->points.size(), 120u);
  EXPECT_EQ(sweep->points[3].x, 10.0f) << "the first cloud with this stamp, not its repeat";
  // Interpolated halfway between the poses at +100 ms and +150 ms.
  EXPECT_NEAR(sweep->pose.x(), 1.25, 1e-9);
  EXPECT_NEAR(sweep->pose.heading(), 0.25, 1e-9);
  EXPECT_NEAR((*source)->EgoPose(s0).x(), 0.25, 1e-9);
  auto jittered = (*source)->Sweep(s1 + 3'000'000);  // a past-sweep query off by LiDAR jitter
  ASSERT_TRUE(jittered.ok());
  EXPECT_EQ(jittered->start_ns, s1);
  EXPECT_FALSE((*source)->Sweep(s1 + 60'000'000).ok()) << "more than half a period from any sweep";

  const auto& c = (*source)->counters();
  EXPECT_EQ(c.clouds, 2u);
  EXPECT_EQ(c.poses, 7u);
  EXPECT_EQ(c.rejected[static_cast<size_t>(SensorInputReject::kBadFields)], 1u);
  EXPECT_EQ(c.rejected[static_cast<size_t>(SensorInputReject::kNonFinitePose)], 1u);
  EXPECT_EQ(c.rejected[static_cast<size_t>(SensorInputReject::kOutOfOrder)], 2u) << "one pose, one cloud";
  const auto r = (*source)->Rejections();
  EXPECT_EQ(r.size(), 3u);
}

TEST(DdsSensorSourceBasicsTest, ACloudNoPoseCoversIsDroppedAsNoPose) {
  const std::string ns = "/v2v_nopose_" + std::to_string(::getpid());
  DdsSensorOptions o;
  o.cloud_topic = ns + "/points";
  o.odometry_topic = ns + "/odom";
  auto source = DdsSensorSource::Create(o);
  ASSERT_TRUE(source.ok());
  ASSERT_TRUE((*source)->Poll().ok());  // subscribes
  auto t = CreateTransport(Vendor::kCyclone);
  ASSERT_TRUE(t.ok());
  auto clouds = (*t)->CreateWriter(TopicKind::kRos2PointCloud2, DdsTopicOfRos2(o.cloud_topic), QosProfileByName("reliable_stream").value());
  ASSERT_TRUE(clouds.ok());
  ASSERT_TRUE(WaitUntil([&] { return (*clouds)->GetStatus().matched > 0; }));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const size_t n = DdsSensorSource::kMaxPendingClouds + 2;
  for (size_t k = 0; k < n; ++k) {  // one cloud at a time, as a 10 Hz driver: none overwritten in the reader
    ASSERT_TRUE((*clouds)->Publish(Cloud(1'000'000'000 + 100'000'000LL * static_cast<int64_t>(k), 10, 0)).ok());
    const uint64_t before = (*source)->counters().rejected[static_cast<size_t>(SensorInputReject::kNoPose)];
    ASSERT_TRUE(WaitUntil([&] {
      EXPECT_TRUE((*source)->Poll().ok());
      return k < DdsSensorSource::kMaxPendingClouds ||
             (*source)->counters().rejected[static_cast<size_t>(SensorInputReject::kNoPose)] > before;
    }, 5.0));
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    ASSERT_TRUE((*source)->Poll().ok());
  }
  EXPECT_EQ((*source)->counters().rejected[static_cast<size_t>(SensorInputReject::kNoPose)], 2u)
      << "the oldest beyond " << DdsSensorSource::kMaxPendingClouds << " waiting";
  EXPECT_EQ((*source)->counters().clouds, 0u) << "no pose: no sweep";
  EXPECT_TRUE((*source)->Schedule().empty());
}

TEST(DdsSensorSourceBasicsTest, BadOptionsAreClearErrors) {
  DdsSensorOptions o;
  o.period_ns = 0;
  EXPECT_FALSE(DdsSensorSource::Create(o).ok());
  o.period_ns = 100'000'000;
  o.cloud_topic.clear();
  EXPECT_FALSE(DdsSensorSource::Create(o).ok());
}

INSTANTIATE_TEST_SUITE_P(CrossVendor, DdsSensorSourceTest,
                         ::testing::Values(VendorPair{Vendor::kCyclone, Vendor::kFastDds},
                                           VendorPair{Vendor::kFastDds, Vendor::kCyclone}),
                         PairName);

}  // namespace
}  // namespace v2v::runtime
