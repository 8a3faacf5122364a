// One suite for both DDS backends, and for both cross-vendor directions: every case runs
// for (writer vendor, reader vendor) in {C->C, F->F, C->F, F->C}.
#include "runtime/transport/transport.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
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
