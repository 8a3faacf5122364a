// A driver's PointCloud2 and a localiser's Odometry as a DDS-fed node takes them
// (runtime/node/ros2_sensor_input.h): a well-formed cloud decodes exactly; every kind of bad
// input is refused with its reason and nothing read past the message.
#include "runtime/node/ros2_sensor_input.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

namespace v2v::runtime {
namespace {

// x y z intensity (float32) + per-point time (float64), 24 bytes a point, as drivers publish.
ros2::PointCloud2 Cloud(const std::vector<SensorPoint>& pts) {
  ros2::PointCloud2 c;
  c.header.stamp = ros2::TimeFromNs(5'000'000'000);
  c.header.frame_id = "base_link";
  c.width = static_cast<uint32_t>(pts.size());
  c.fields = {{"x", 0, ros2::kFloat32, 1}, {"y", 4, ros2::kFloat32, 1}, {"z", 8, ros2::kFloat32, 1},
              {"intensity", 12, ros2::kFloat32, 1}, {"time_stamp", 16, ros2::kFloat64, 1}};
  c.point_step = 24;
  c.row_step = 24 * c.width;
  c.data.resize(c.row_step);
  for (size_t i = 0; i < pts.size(); ++i) {
    std::memcpy(&c.data[24 * i], &pts[i], 16);
    const double t = 1e-5 * static_cast<double>(i);
    std::memcpy(&c.data[24 * i + 16], &t, 8);
  }
  return c;
}

const std::vector<SensorPoint> kPoints = {{1.5f, -2.0f, 0.25f, 0.5f}, {40.0f, 3.0f, -1.5f, 1.0f}, {-7.0f, 0.0f, 2.0f, 0.0f}};

TEST(Ros2SensorInputTest, AWellFormedCloudDecodesExactly) {
  std::vector<SensorPoint> out;
  ASSERT_EQ(DecodePointCloud2(Cloud(kPoints), {}, &out), SensorInputReject::kNone);
  ASSERT_EQ(out.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(out[i].x, kPoints[i].x);
    EXPECT_EQ(out[i].y, kPoints[i].y);
    EXPECT_EQ(out[i].z, kPoints[i].z);
    EXPECT_EQ(out[i].intensity, kPoints[i].intensity);
  }
}

TEST(Ros2SensorInputTest, Uint8IntensityIsScaledAndNonFinitePointsAreSkipped) {
  ros2::PointCloud2 c = Cloud(kPoints);
  c.fields[3].datatype = ros2::kUint8;
  c.data[24 * 1 + 12] = 255;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(&c.data[24 * 2 + 4], &nan, 4);
  c.is_dense = false;
  std::vector<SensorPoint> out;
  ASSERT_EQ(DecodePointCloud2(c, {}, &out), SensorInputReject::kNone);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_FLOAT_EQ(out[1].intensity, 1.0f);
}

TEST(Ros2SensorInputTest, BadCloudsAreRefusedWithTheirReason) {
  std::vector<SensorPoint> out;
  auto refused = [&](ros2::PointCloud2 c) { return DecodePointCloud2(c, {}, &out); };
  {
    ros2::PointCloud2 c = Cloud(kPoints);
    c.fields[0].datatype = ros2::kFloat64;  // x as double
    EXPECT_EQ(refused(c), SensorInputReject::kBadFields);
  }
  {
    ros2::PointCloud2 c = Cloud(kPoints);
    c.fields.erase(c.fields.begin() + 3);  // no intensity
    EXPECT_EQ(refused(c), SensorInputReject::kBadFields);
  }
  {
    ros2::PointCloud2 c = Cloud(kPoints);
    c.fields[2].name = "height";
    EXPECT_EQ(refused(c), SensorInputReject::kBadFields);
  }
  {
    ros2::PointCloud2 c = Cloud(kPoints);
    c.data.pop_back();  // data shorter than row_step x height
    EXPECT_EQ(refused(c), SensorInputReject::kBadLayout);
  }
  {
    ros2::PointCloud2 c = Cloud(kPoints);
    c.fields[3].offset = 22;  // intensity runs past point_step
    EXPECT_EQ(refused(c), SensorInputReject::kBadLayout);
  }
  {
    ros2::PointCloud2 c = Cloud(kPoints);
    c.is_bigendian = true;
    EXPECT_EQ(refused(c), SensorInputReject::kBadLayout);
  }
  {
    ros2::PointCloud2 c = Cloud({});
    c.height = 4'000'000'000u;  // no points in billions of empty rows
    EXPECT_EQ(refused(c), SensorInputReject::kBadLayout);
  }
  {
    ros2::PointCloud2 c = Cloud(kPoints);
    c.row_step = 8;  // rows overlapping points
    EXPECT_EQ(refused(c), SensorInputReject::kBadLayout);
  }
  {
    // 10 M points claimed by the header: refused before a byte is read (the data is 72 bytes).
    ros2::PointCloud2 c = Cloud(kPoints);
    c.width = 10'000'000;
    EXPECT_EQ(refused(c), SensorInputReject::kTooManyPoints);
    c.width = 4'000'000'000u, c.height = 4'000'000'000u;  // the product overflows 32 bits
    EXPECT_EQ(refused(c), SensorInputReject::kTooManyPoints);
  }
}

TEST(Ros2SensorInputTest, OdometryGivesThePlanarPoseAndBadPosesAreRefused) {
  ros2::Odometry o;
  o.pose.position = {120.0, -35.5, 0.3};
  o.pose.orientation = {0, 0, std::sin(0.6), std::cos(0.6)};  // yaw 1.2
  Se2 pose;
  ASSERT_EQ(DecodeOdometry(o, {}, &pose), SensorInputReject::kNone);
  EXPECT_DOUBLE_EQ(pose.x(), 120.0);
  EXPECT_DOUBLE_EQ(pose.y(), -35.5);
  EXPECT_NEAR(pose.heading(), 1.2, 1e-12);
  ros2::Odometry nan = o;
  nan.pose.position.y = std::nan("");
  EXPECT_EQ(DecodeOdometry(nan, {}, &pose), SensorInputReject::kNonFinitePose);
  ros2::Odometry far = o;
  far.pose.position.x = 1e7;
  EXPECT_EQ(DecodeOdometry(far, {}, &pose), SensorInputReject::kPoseOutOfBounds);
  ros2::Odometry unnormalised = o;
  unnormalised.pose.orientation.w = 2;
  EXPECT_EQ(DecodeOdometry(unnormalised, {}, &pose), SensorInputReject::kPoseOutOfBounds);
  EXPECT_STREQ(SensorInputRejectName(SensorInputReject::kOutOfOrder), "out_of_order");
}

TEST(Ros2SensorInputTest, StampsMustIncreasePerStreamAndAFarJumpBackRestartsIt) {
  using V = StampOrder::Verdict;
  StampOrder order;
  EXPECT_EQ(order.Check(100), V::kAccept);
  EXPECT_EQ(order.Check(200), V::kAccept);
  EXPECT_EQ(order.Check(200), V::kOutOfOrder) << "a repeat";
  EXPECT_EQ(order.Check(150), V::kOutOfOrder) << "from the past";
  EXPECT_EQ(order.Check(300), V::kAccept);
  // One sample from the far future must not blind the stream for good.
  EXPECT_EQ(order.Check(300 + 3'600'000'000'000), V::kAccept);
  EXPECT_EQ(order.Check(400), V::kRestart);
  EXPECT_EQ(order.Check(500), V::kAccept);
}

}  // namespace
}  // namespace v2v::runtime
