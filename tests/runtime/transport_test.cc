// One suite for both DDS backends, and for both cross-vendor directions: every case runs
// for (writer vendor, reader vendor) in {C->C, F->F, C->F, F->C}.
#include "runtime/transport/transport.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <thread>

namespace v2v::runtime {
namespace {

struct VendorPair {
  Vendor writer, reader;
};

std::string PairName(const ::testing::TestParamInfo<VendorPair>& p) {
  return std::string(VendorName(p.param.writer)) + "_to_" + VendorName(p.param.reader);
}

bool WaitUntil(const std::function<bool()>& pred, double seconds = 15.0) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return pred();
}

class TransportTest : public ::testing::TestWithParam<VendorPair> {
 protected:
  void SetUp() override {
    auto w = CreateTransport(GetParam().writer);
    ASSERT_TRUE(w.ok()) << w.status();
    auto r = CreateTransport(GetParam().reader);
    ASSERT_TRUE(r.ok()) << r.status();
    writer_side_ = std::move(*w);
    reader_side_ = std::move(*r);
  }
  // Topic names unique per process and test, so parallel test processes never cross-talk.
  std::string Topic(const std::string& base) const {
    return base + "_" + std::to_string(::getpid()) + "_" +
           ::testing::UnitTest::GetInstance()->current_test_info()->name();
  }
  // Creates a matched writer/reader pair.
  void Connect(TopicKind kind, const std::string& topic, const QosProfile& qos) {
    auto w = writer_side_->CreateWriter(kind, topic, qos);
    ASSERT_TRUE(w.ok()) << w.status();
    auto r = reader_side_->CreateReader(kind, topic, qos);
    ASSERT_TRUE(r.ok()) << r.status();
    writer_ = std::move(*w);
    reader_ = std::move(*r);
    ASSERT_TRUE(WaitUntil([&] { return writer_->GetStatus().matched > 0 && reader_->GetStatus().matched > 0; }))
        << "discovery did not complete";
    // Measured: a reliable Cyclone reader drops a large Fast DDS sample written in the first
    // ~100 ms after both sides report the match (it has not seen the writer's first
    // heartbeat yet); streams at 10 Hz lose at most that first frame. Tests let it settle.
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
  std::vector<Received> Receive(size_t n, double seconds = 10.0) {
    std::vector<Received> got;
    WaitUntil([&] {
      reader_->WaitForData(50'000'000);
      auto t = reader_->Take(&got, 64);
      EXPECT_TRUE(t.ok());
      return got.size() >= n;
    }, seconds);
    return got;
  }

  std::unique_ptr<Transport> writer_side_, reader_side_;
  std::unique_ptr<Writer> writer_;
  std::unique_ptr<Reader> reader_;
};

FeatureFrame MakeFeatures(size_t bytes, uint64_t seq) {
  FeatureFrame f;
  f.header.sender_id = 7;
  f.header.seq = seq;
  f.header.sweep_start_ns = 1'234'567'890 + static_cast<int64_t>(seq);
  f.header.pose = {1.5, -2.5, 0.25, 0.9, 0.1, -0.2, 0.3};
  f.codec_id = static_cast<uint16_t>(FeatureCodecId::kLearnedHyperprior);
  f.codec_version = 3;
  f.channels = 32, f.height = 100, f.width = 250, f.crc32c = 0xDEADBEEF;
  f.bitstream.resize(bytes);
  for (size_t i = 0; i < bytes; ++i) f.bitstream[i] = static_cast<uint8_t>((i * 131 + seq) & 0xFF);
  return f;
}

TEST_P(TransportTest, FeatureFrameRoundTripsEveryField) {
  Connect(TopicKind::kFeatureFrame, Topic("features"), QosProfileByName("reliable_stream").value());
  const FeatureFrame sent = MakeFeatures(30'000, 5);
  ASSERT_TRUE(writer_->Publish(sent).ok());
  const auto got = Receive(1);
  ASSERT_EQ(got.size(), 1u);
  const auto& f = std::get<FeatureFrame>(got[0].message);
  EXPECT_EQ(f.header.sender_id, 7u);
  EXPECT_EQ(f.header.seq, 5u);
  EXPECT_EQ(f.header.sweep_start_ns, sent.header.sweep_start_ns);
  EXPECT_EQ(f.header.pose.qz, 0.3);
  EXPECT_EQ(f.header.version_major, kMessageVersionMajor);
  EXPECT_EQ(f.codec_id, 2);
  EXPECT_EQ(f.codec_version, 3);
  EXPECT_EQ(f.width, 250u);
  EXPECT_EQ(f.crc32c, 0xDEADBEEFu);
  EXPECT_EQ(f.bitstream, sent.bitstream);
  EXPECT_GT(got[0].info.source_timestamp_ns, 0);
  EXPECT_NE(got[0].info.writer_id, 0u);
  // The id is the writer's GUID, the same on both sides in either vendor (writer_registry.h).
  EXPECT_EQ(got[0].info.writer_id, writer_->Id()) << "writer " << VendorName(GetParam().writer) << ", reader "
                                                   << VendorName(GetParam().reader);
}

// The production profile (best effort: the radio has no ACKs). Loopback UDP may in rare
// cases drop a fragment of a 3 MB burst; at most one of ten frames may be missing.
TEST_P(TransportTest, ThreeMegabyteFramesGetThroughAtTenHertz) {
  Connect(TopicKind::kFeatureFrame, Topic("big"), SensorStreamQos());
  std::vector<Received> got;
  constexpr uint64_t kFrames = 10;
  for (uint64_t i = 0; i < kFrames; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    ASSERT_TRUE(writer_->Publish(MakeFeatures(3'000'000, i)).ok());
    // The reader keeps the last 4 samples (sensor_stream depth), so it takes as it goes.
    while (std::chrono::steady_clock::now() < t0 + std::chrono::milliseconds(100)) {
      reader_->WaitForData(10'000'000);
      ASSERT_TRUE(reader_->Take(&got, 64).ok());
    }
  }
  WaitUntil([&] {
    reader_->WaitForData(10'000'000);
    reader_->Take(&got, 64).ok();
    return got.size() >= kFrames;
  }, 2.0);
  EXPECT_GE(got.size(), kFrames - 1);
  uint64_t last = 0;
  for (size_t i = 0; i < got.size(); ++i) {
    const auto& f = std::get<FeatureFrame>(got[i].message);
    if (i > 0) {
      EXPECT_GT(f.header.seq, last) << "in order";
    }
    last = f.header.seq;
    EXPECT_EQ(f.bitstream, MakeFeatures(3'000'000, f.header.seq).bitstream);
  }
}

TEST_P(TransportTest, DetectionLidarAndControlMessagesRoundTrip) {
  {
    Connect(TopicKind::kDetectionFrame, Topic("dets"), QosProfileByName("reliable_stream").value());
    DetectionFrame d;
    d.header.sender_id = 3;
    for (int i = 0; i < 40; ++i) {
      Detection det{1.0f * i, -2.0f, 4.5f, 1.8f, 0.3f, 0.9f, {}};
      for (int k = 0; k < 12; ++k) det.waypoints[static_cast<size_t>(k)] = 0.5f * k + i;
      d.detections.push_back(det);
    }
    ASSERT_TRUE(writer_->Publish(d).ok());
    const auto got = Receive(1);
    ASSERT_EQ(got.size(), 1u);
    const auto& g = std::get<DetectionFrame>(got[0].message);
    ASSERT_EQ(g.detections.size(), 40u);
    EXPECT_EQ(g.detections[39].x, 39.0f);
    EXPECT_EQ(g.detections[39].waypoints[11], 5.5f + 39);
  }
  {
    Connect(TopicKind::kLidarFrame, Topic("lidar"), QosProfileByName("reliable_stream").value());
    LidarFrame l;
    l.codec_id = static_cast<uint16_t>(LidarCodecId::kDraco);
    l.num_points = 1000;
    l.payload.assign(4321, 0x5A);
    ASSERT_TRUE(writer_->Publish(l).ok());
    const auto got = Receive(1);
    ASSERT_EQ(got.size(), 1u);
    EXPECT_EQ(std::get<LidarFrame>(got[0].message).payload, l.payload);
    EXPECT_EQ(std::get<LidarFrame>(got[0].message).num_points, 1000u);
  }
  {
    Connect(TopicKind::kFleetControl, Topic("control"), ControlQos());
    ASSERT_TRUE(writer_->Publish(FleetControl{1, 42, 0.5, 99}).ok());
    const auto got = Receive(1);
    ASSERT_EQ(got.size(), 1u);
    const auto& c = std::get<FleetControl>(got[0].message);
    EXPECT_EQ(c.command, 1);
    EXPECT_EQ(c.epoch_unix_ns, 42);
    EXPECT_EQ(c.time_scale, 0.5);
    EXPECT_EQ(c.run_id, 99u);
  }
}

// Every field of a ROS 2 message, exactly (hex floats), for comparing two of them.
std::string Dump(const ros2::PredictedObjects& m) {
  std::string s;
  char b[64];
  auto num = [&](double v) { std::snprintf(b, sizeof(b), "%a ", v), s += b; };
  auto vec = [&](const ros2::Vector3& v) { num(v.x), num(v.y), num(v.z); };
  auto pose = [&](const ros2::Pose& p) { vec(p.position), num(p.orientation.x), num(p.orientation.y), num(p.orientation.z), num(p.orientation.w); };
  auto cov = [&](const ros2::Covariance& c) { for (double v : c) num(v); };
  num(m.header.stamp.sec), num(m.header.stamp.nanosec), s += m.header.frame_id + "|";
  for (const ros2::PredictedObject& o : m.objects) {
    for (uint8_t u : o.object_id) num(u);
    num(o.existence_probability);
    for (const auto& c : o.classification) num(c.label), num(c.probability);
    const ros2::PredictedObjectKinematics& k = o.kinematics;
    pose(k.initial_pose), cov(k.initial_pose_covariance), vec(k.initial_twist_linear), vec(k.initial_twist_angular);
    cov(k.initial_twist_covariance), vec(k.initial_acceleration_linear), vec(k.initial_acceleration_angular);
    cov(k.initial_acceleration_covariance);
    for (const auto& p : k.predicted_paths) {
      for (const auto& q : p.path) pose(q);
      num(p.time_step.sec), num(p.time_step.nanosec), num(p.confidence), s += "/";
    }
    num(o.shape.type);
    for (const auto& pt : o.shape.footprint) num(pt.x), num(pt.y), num(pt.z);
    vec(o.shape.dimensions), s += "|";
  }
  return s;
}

// Autoware's PredictedObjects under ROS 2's DDS type name, on an rt/ topic, with the QoS
// Autoware publishes it with: every field arrives, in every vendor direction.
TEST_P(TransportTest, Ros2PredictedObjectsRoundTripEveryField) {
  Connect(TopicKind::kRos2PredictedObjects, DdsTopicOfRos2("/v2v_test" + Topic("") + "/objects"), Ros2ObjectsQos());
  ros2::PredictedObjects sent;
  sent.header.stamp = ros2::TimeFromNs(-1'500'000'001);
  sent.header.frame_id = "base_link";
  for (int i = 0; i < 3; ++i) {
    ros2::PredictedObject o;
    for (size_t b = 0; b < 16; ++b) o.object_id[b] = static_cast<uint8_t>(17 * i + static_cast<int>(b));
    o.existence_probability = 0.25f * static_cast<float>(i + 1);
    o.classification = {{ros2::kCar, 0.75f}, {ros2::kTruck, 0.25f}};
    ros2::PredictedObjectKinematics& k = o.kinematics;
    k.initial_pose = {{1.0 + i, -2.0, 0.8}, {0, 0, std::sin(0.15), std::cos(0.15)}};
    for (size_t c = 0; c < 36; ++c) {
      k.initial_pose_covariance[c] = 0.01 * static_cast<double>(c);
      k.initial_twist_covariance[c] = -0.5 * static_cast<double>(c);
      k.initial_acceleration_covariance[c] = 1e-9 * static_cast<double>(c + i);
    }
    k.initial_twist_linear = {3.5, -0.25, 0}, k.initial_twist_angular = {0, 0, 0.125};
    k.initial_acceleration_linear = {0.5, 0, 0}, k.initial_acceleration_angular = {0, 0, -0.0625};
    for (int p = 0; p < 2; ++p) {
      ros2::PredictedPath path;
      for (int q = 0; q < 7; ++q) path.path.push_back({{0.5 * q, 0.1 * p, 0.8}, {0, 0, 0.01 * q, 1}});
      path.time_step = ros2::TimeFromNs(500'000'000);
      path.confidence = p ? 0.3f : 0.7f;
      k.predicted_paths.push_back(path);
    }
    o.shape.type = i == 2 ? ros2::kPolygon : ros2::kBoundingBox;
    if (i == 2) o.shape.footprint = {{1, 1, 0}, {-1, 1, 0}, {-1, -1, 0}};
    o.shape.dimensions = {4.5, 1.9, 1.6};
    sent.objects.push_back(o);
  }
  ASSERT_TRUE(writer_->Publish(sent).ok());
  const auto got = Receive(1);
  ASSERT_EQ(got.size(), 1u);
  const auto& r = std::get<ros2::PredictedObjects>(got[0].message);
  EXPECT_EQ(r.header.stamp.sec, -2);
  EXPECT_EQ(r.header.stamp.nanosec, 499'999'999u);
  EXPECT_EQ(Dump(r), Dump(sent));
}

// A LiDAR driver's cloud and a localiser's odometry in ROS 2's layout (what a DDS-fed node
// takes): every field and byte arrives, a full sweep's worth of points included.
TEST_P(TransportTest, Ros2PointCloud2AndOdometryRoundTripEveryField) {
  {
    Connect(TopicKind::kRos2PointCloud2, DdsTopicOfRos2("/v2v_test" + Topic("") + "/points"),
            QosProfileByName("reliable_stream").value());
    ros2::PointCloud2 c;
    c.header = {ros2::TimeFromNs(1'700'000'000'123'456'789), "lidar_top"};
    c.width = 40'000;
    c.fields = {{"x", 0, ros2::kFloat32, 1}, {"y", 4, ros2::kFloat32, 1}, {"z", 8, ros2::kFloat32, 1},
                {"intensity", 12, ros2::kFloat32, 1}, {"time_stamp", 16, ros2::kFloat64, 1}};
    c.point_step = 24, c.row_step = 24 * c.width;
    c.data.resize(c.row_step);
    for (size_t i = 0; i < c.data.size(); ++i) c.data[i] = static_cast<uint8_t>((i * 7919) >> 3);
    c.is_dense = false;
    // At 10 Hz, as a driver publishes (reliable Fast DDS -> Cyclone may lose the first large
    // sample after matching: see Connect).
    std::vector<Received> got;
    for (int i = 0; i < 30 && got.empty(); ++i) {
      ASSERT_TRUE(writer_->Publish(c).ok());
      reader_->WaitForData(100'000'000);
      ASSERT_TRUE(reader_->Take(&got, 1).ok());
    }
    ASSERT_GE(got.size(), 1u);
    const auto& r = std::get<ros2::PointCloud2>(got[0].message);
    EXPECT_EQ(r.header.stamp, c.header.stamp);
    EXPECT_EQ(r.header.frame_id, "lidar_top");
    EXPECT_EQ(r.height, 1u);
    EXPECT_EQ(r.width, c.width);
    ASSERT_EQ(r.fields.size(), 5u);
    EXPECT_EQ(r.fields[4].name, "time_stamp");
    EXPECT_EQ(r.fields[4].offset, 16u);
    EXPECT_EQ(r.fields[4].datatype, ros2::kFloat64);
    EXPECT_EQ(r.point_step, 24u);
    EXPECT_EQ(r.row_step, c.row_step);
    EXPECT_FALSE(r.is_dense);
    EXPECT_FALSE(r.is_bigendian);
    EXPECT_EQ(r.data, c.data);
  }
  {
    Connect(TopicKind::kRos2Odometry, DdsTopicOfRos2("/v2v_test" + Topic("") + "/odom"), QosProfileByName("reliable_stream").value());
    ros2::Odometry o;
    o.header = {ros2::TimeFromNs(42'000'000'001), "map"};
    o.child_frame_id = "base_link";
    o.pose = {{100.25, -3.5, 0.125}, {0, 0, std::sin(0.4), std::cos(0.4)}};
    for (size_t i = 0; i < 36; ++i) o.pose_covariance[i] = 0.5 * static_cast<double>(i), o.twist_covariance[i] = -1.0 * static_cast<double>(i);
    o.twist_linear = {8.5, 0.25, 0}, o.twist_angular = {0, 0, 0.0625};
    ASSERT_TRUE(writer_->Publish(o).ok());
    const auto got = Receive(1);
    ASSERT_EQ(got.size(), 1u);
    const auto& r = std::get<ros2::Odometry>(got[0].message);
    EXPECT_EQ(r.header.stamp, o.header.stamp);
    EXPECT_EQ(r.header.frame_id, "map");
    EXPECT_EQ(r.child_frame_id, "base_link");
    EXPECT_EQ(r.pose.position.x, 100.25);
    EXPECT_EQ(r.pose.orientation.z, std::sin(0.4));
    EXPECT_EQ(r.pose.orientation.w, std::cos(0.4));
    EXPECT_EQ(r.pose_covariance, o.pose_covariance);
    EXPECT_EQ(r.twist_covariance, o.twist_covariance);
    EXPECT_EQ(r.twist_linear.x, 8.5);
    EXPECT_EQ(r.twist_angular.z, 0.0625);
  }
}

TEST_P(TransportTest, WrongMessageTypeIsRejectedAndNothingIsSent) {
  Connect(TopicKind::kFeatureFrame, Topic("typed"), SensorStreamQos());
  const Status s = writer_->Publish(FleetControl{});
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  std::vector<Received> got;
  reader_->WaitForData(200'000'000);
  EXPECT_EQ(reader_->Take(&got).value(), 0u);
}

TEST_P(TransportTest, DeadlineMissIsReportedWhenASenderGoesQuiet) {
  QosProfile q = SensorStreamQos();
  q.deadline_ns = 100'000'000;
  Connect(TopicKind::kFeatureFrame, Topic("deadline"), q);
  ASSERT_TRUE(writer_->Publish(MakeFeatures(100, 0)).ok());
  EXPECT_TRUE(WaitUntil([&] { return reader_->GetStatus().deadline_missed > 0; }, 5.0));
  EXPECT_TRUE(WaitUntil([&] { return writer_->GetStatus().deadline_missed > 0; }, 5.0));
}

INSTANTIATE_TEST_SUITE_P(AllVendorPairs, TransportTest,
                         ::testing::Values(VendorPair{Vendor::kCyclone, Vendor::kCyclone},
                                           VendorPair{Vendor::kFastDds, Vendor::kFastDds},
                                           VendorPair{Vendor::kCyclone, Vendor::kFastDds},
                                           VendorPair{Vendor::kFastDds, Vendor::kCyclone}),
                         PairName);

TEST(TransportFactoryTest, VendorNamesAndBadConfig) {
  EXPECT_EQ(ParseVendor("cyclone").value(), Vendor::kCyclone);
  EXPECT_EQ(ParseVendor("fastdds").value(), Vendor::kFastDds);
  EXPECT_EQ(ParseVendor("opendds").status().message(), "unknown DDS vendor 'opendds' (expected cyclone or fastdds)");
  TransportOptions o;
  o.config_file = "/nonexistent/dds.xml";
  EXPECT_FALSE(CreateTransport(Vendor::kCyclone, o).ok());
  EXPECT_FALSE(CreateTransport(Vendor::kFastDds, o).ok());
  EXPECT_EQ(QosProfileByName("fast").status().code(), StatusCode::kNotFound);
}

}  // namespace
}  // namespace v2v::runtime
