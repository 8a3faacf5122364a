// Fused detections as Autoware PredictedObjects (runtime/predicted_objects.h): every field a
// ROS 2 planner reads is where the header says it is.
#include "runtime/predicted_objects.h"

#include <gtest/gtest.h>

#include <cmath>

#include "runtime/pose6.h"

namespace v2v::runtime {
namespace {

double Yaw(const ros2::Quaternion& q) { return 2 * std::atan2(q.z, q.w); }

DetectionFrame OneCarDrivingLeft() {
  DetectionFrame f;
  f.header.sender_id = 0x01020304;
  f.header.seq = 42;
  f.header.sweep_start_ns = 12'345'678'901;
  Detection d{10.0f, -4.0f, 4.5f, 1.9f, static_cast<float>(M_PI / 2), 0.8f, {}};
  for (int k = 0; k < 6; ++k) {  // +2 m along y per 0.5 s: 4 m/s toward the object's heading
    d.waypoints[static_cast<size_t>(2 * k)] = 10.0f;
    d.waypoints[static_cast<size_t>(2 * k + 1)] = -4.0f + 2.0f * static_cast<float>(k + 1);
  }
  f.detections = {d, d};
  f.detections[1].waypoints.fill(0);  // a second box whose forecast is garbage still converts
  return f;
}

TEST(PredictedObjectsTest, BoxForecastAndScoreLandInAutowaresFields) {
  const ros2::PredictedObjects m = ToPredictedObjects(OneCarDrivingLeft());
  EXPECT_EQ(m.header.frame_id, "map") << "Autoware's frame for objects (the receiver is at the origin here)";
  EXPECT_EQ(m.header.stamp.sec, 12);
  EXPECT_EQ(m.header.stamp.nanosec, 345'678'901u);
  ASSERT_EQ(m.objects.size(), 2u);
  const ros2::PredictedObject& o = m.objects[0];
  EXPECT_FLOAT_EQ(o.existence_probability, 0.8f);
  ASSERT_EQ(o.classification.size(), 1u);
  EXPECT_EQ(o.classification[0].label, ros2::kCar);
  const ros2::PredictedObjectKinematics& k = o.kinematics;
  EXPECT_DOUBLE_EQ(k.initial_pose.position.x, 10.0);
  EXPECT_DOUBLE_EQ(k.initial_pose.position.y, -4.0);
  EXPECT_DOUBLE_EQ(k.initial_pose.position.z, 0.8) << "half the nominal height";
  EXPECT_NEAR(Yaw(k.initial_pose.orientation), M_PI / 2, 1e-6);
  EXPECT_NEAR(k.initial_twist_linear.x, 4.0, 1e-5) << "forward speed in the object's frame";
  EXPECT_NEAR(k.initial_twist_linear.y, 0.0, 1e-5);
  ASSERT_EQ(k.predicted_paths.size(), 1u);
  const ros2::PredictedPath& p = k.predicted_paths[0];
  EXPECT_EQ(p.time_step.sec, 0);
  EXPECT_EQ(p.time_step.nanosec, 500'000'000u);
  ASSERT_EQ(p.path.size(), 7u) << "now, then +0.5 ... +3.0 s";
  EXPECT_DOUBLE_EQ(p.path[6].position.y, 8.0);
  for (const ros2::Pose& q : p.path) EXPECT_NEAR(Yaw(q.orientation), M_PI / 2, 1e-6);
  EXPECT_EQ(o.shape.type, ros2::kBoundingBox);
  EXPECT_DOUBLE_EQ(o.shape.dimensions.x, 4.5);
  EXPECT_NEAR(o.shape.dimensions.y, 1.9, 1e-6);
  EXPECT_DOUBLE_EQ(o.shape.dimensions.z, 1.6);
  // Ids: (sender, seq, index) little-endian, distinct per object.
  EXPECT_EQ(o.object_id[0], 0x04);
  EXPECT_EQ(o.object_id[3], 0x01);
  EXPECT_EQ(o.object_id[4], 42);
  EXPECT_NE(m.objects[0].object_id, m.objects[1].object_id);
  for (const ros2::Pose& q : m.objects[1].kinematics.predicted_paths[0].path) {
    EXPECT_TRUE(std::isfinite(q.position.x) && std::isfinite(Yaw(q.orientation)));
  }
}

TEST(PredictedObjectsTest, BoxesGoIntoTheMapFrameOfTheReceiversPoseOrStayInItsOwn) {
  DetectionFrame f = OneCarDrivingLeft();
  f.header.pose = ToPose6(Se2(100.0, 50.0, M_PI / 2));  // the receiver faces +y at (100, 50)
  const ros2::PredictedObjects world = ToPredictedObjects(f);
  EXPECT_EQ(world.header.frame_id, "map");
  const ros2::PredictedObjectKinematics& k = world.objects[0].kinematics;
  // Local (10, -4) heading +90 deg -> world (100 + 4, 50 + 10), heading 180 deg.
  EXPECT_NEAR(k.initial_pose.position.x, 104.0, 1e-9);
  EXPECT_NEAR(k.initial_pose.position.y, 60.0, 1e-9);
  EXPECT_NEAR(std::abs(Yaw(k.initial_pose.orientation)), M_PI, 1e-6);
  EXPECT_NEAR(k.initial_twist_linear.x, 4.0, 1e-5) << "twists stay in the object's frame";
  const ros2::Pose& last = k.predicted_paths[0].path.back();  // local (10, 8) -> world (92, 60)
  EXPECT_NEAR(last.position.x, 92.0, 1e-5);
  EXPECT_NEAR(last.position.y, 60.0, 1e-5);
  PredictedObjectsOptions own;
  own.world_frame = false;
  const ros2::PredictedObjects local = ToPredictedObjects(f, own);
  EXPECT_EQ(local.header.frame_id, "base_link");
  EXPECT_DOUBLE_EQ(local.objects[0].kinematics.initial_pose.position.x, 10.0);
}

TEST(PredictedObjectsTest, BoxesBelowTheMinimumScoreAreLeftOut) {
  DetectionFrame f = OneCarDrivingLeft();
  f.detections[1].score = 0.3f;
  PredictedObjectsOptions o;
  o.min_score = 0.5;
  const ros2::PredictedObjects m = ToPredictedObjects(f, o);
  ASSERT_EQ(m.objects.size(), 1u);
  EXPECT_FLOAT_EQ(m.objects[0].existence_probability, 0.8f);
}

TEST(PredictedObjectsTest, NegativeStampsNormaliseAsRos2Does) {
  EXPECT_EQ(ros2::TimeFromNs(-1).sec, -1);
  EXPECT_EQ(ros2::TimeFromNs(-1).nanosec, 999'999'999u);
  EXPECT_EQ(ros2::NsFromTime(ros2::TimeFromNs(-1'500'000'001)), -1'500'000'001);
  EXPECT_EQ(DdsTopicOfRos2("/perception/object_recognition/objects"), "rt/perception/object_recognition/objects");
}

}  // namespace
}  // namespace v2v::runtime
