// VehicleNode with a live sensor (SensorSource::IsLive): sweeps join the run as they arrive, on
// the wall clock; the run ends after max_sweeps or at Stop(); the source's refusals reach the
// summary; a failing source ends the run with its error; --mcap records each sweep and each DDS
// sample written. (Simulated sensors: the fleet tests.)
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "mcap/mcap_reader.h"
#include "runtime/node/vehicle_node.h"
#include "runtime/record/detection_json.h"
#include "runtime/sim_clock.h"
#include "runtime/transport/cdr.h"

namespace v2v::runtime {
namespace {

// Sweep k starts at t0 + k * period and arrives at its end (as a driver publishes it).
class FakeLiveSource final : public SensorSource {
 public:
  FakeLiveSource(int64_t t0, int64_t period, int count) : t0_(t0), period_(period), count_(count) {}
  bool IsLive() const override { return true; }
  StatusOr<std::vector<SweepSlot>> Poll() override {
    if (fail_after_ >= 0 && static_cast<int>(schedule_.size()) >= fail_after_) return DataLossError("driver gone");
    std::vector<SweepSlot> fresh;
    const int64_t now = SimClock::WallNowNs();
    while (static_cast<int>(schedule_.size()) < count_) {
      const int k = static_cast<int>(schedule_.size());
      const int64_t start = t0_ + k * period_;
      if (start + period_ > now) break;
      schedule_.push_back({k, start});
      fresh.push_back(schedule_.back());
    }
    return fresh;
  }
  int64_t SweepPeriodNs() const override { return period_; }
  const std::vector<SweepSlot>& Schedule() const override { return schedule_; }
  Se2 EgoPose(int64_t t) const override { return Se2(static_cast<double>(t - t0_) * 1e-9, 0, 0); }
  StatusOr<SensorSweep> Sweep(int64_t start) override { return SensorSweep{start, EgoPose(start), {}}; }
  RotatedBox EgoFootprint() const override { return {}; }
  std::vector<std::pair<std::string, uint64_t>> Rejections() const override { return {{"no_pose", 2}}; }
  void FailAfter(int sweeps) { fail_after_ = sweeps; }

 private:
  int64_t t0_, period_;
  int count_;
  int fail_after_ = -1;
  std::vector<SweepSlot> schedule_;
};

NodeOptions LiveOptions(const std::string& name) {
  NodeOptions o;
  o.id = 7;
  o.topic_suffix = "_" + name + std::to_string(::getpid());
  o.link.policy = LinkPolicy::kIdeal;
  o.window = {100'000'000, 300'000'000};
  return o;
}

std::unique_ptr<SweepProcessor> Synthetic() {
  auto p = std::make_unique<SyntheticProcessor>(1000);
  p->set_sender(7);
  return p;
}

TEST(VehicleNodeLiveTest, SweepsArePublishedAsTheyArriveAndTheRunEndsAfterMaxSweeps) {
  const int64_t period = 50'000'000;
  FakeLiveSource sensor(SimClock::WallNowNs() + 200'000'000, period, 100);
  NodeOptions o = LiveOptions("live");
  o.max_sweeps = 4;
  o.metrics_path = "/tmp/v2v_live_node" + o.topic_suffix + ".jsonl";
  o.mcap_path = "/tmp/v2v_live_node" + o.topic_suffix + ".mcap";
  o.mcap_run_json = "{\"test\":1}";
  std::vector<int> truth_frames;
  o.ground_truth = [&truth_frames](int frame) {
    truth_frames.push_back(frame);
    return std::vector<GroundTruthBox>{{RotatedBox{Eigen::Vector2d(10, -2), 4.5, 1.9, 0.3}, 1.5, false}};
  };
  auto node = VehicleNode::Create(o, sensor, Synthetic());
  ASSERT_TRUE(node.ok()) << node.status().message();
  const auto summary = (*node)->Run();
  ASSERT_TRUE(summary.ok()) << summary.status().message();
  EXPECT_EQ(summary->sweeps, 4);
  EXPECT_EQ(summary->sent_frames, 4u);
  EXPECT_FALSE(summary->stopped_early);
  ASSERT_EQ(summary->sensor_rejected.size(), 1u);
  EXPECT_EQ(summary->sensor_rejected[0].first, "no_pose");
  EXPECT_NE(NodeSummaryToJson(*summary).find("\"sensor_rejected\":{\"no_pose\":2}"), std::string::npos);
  // One line per sweep, frames 0..3 at the source's start times (wall-clock ns).
  std::ifstream in(o.metrics_path);
  std::string line;
  std::vector<int64_t> starts;
  std::smatch m;
  while (std::getline(in, line))
    if (std::regex_search(line, m, std::regex(R"("t_ns":(\d+))")) && line.find("\"sweep\"") != std::string::npos)
      starts.push_back(std::stoll(m[1]));
  ASSERT_EQ(starts.size(), 4u);
  for (size_t k = 0; k < starts.size(); ++k) EXPECT_EQ(starts[k], sensor.Schedule()[k].start_ns);
  std::remove(o.metrics_path.c_str());
  // The MCAP recording: the run, then per sweep a transform, a scene update, a status and the
  // fused frame, in order; and as CDR (omgidl schema: the IDL) every DDS sample the node wrote.
  auto rec = mcap::ReadMcap(o.mcap_path);
  ASSERT_TRUE(rec.ok()) << rec.status().message();
  EXPECT_FALSE(rec->truncated) << rec->truncation;
  std::vector<const mcap::Message*> json, sent_features, sent_detections, truth;
  for (const mcap::Message& msg : rec->messages) {
    const mcap::Channel& ch = rec->channels.at(msg.channel_id);
    if (ch.topic == "/vehicle_7/ground_truth") {
      truth.push_back(&msg);
      continue;
    }
    if (ch.message_encoding == "json") json.push_back(&msg);
    if (ch.topic == "/vehicle_7/dds/sent/v2v_features" + o.topic_suffix) sent_features.push_back(&msg);
    if (ch.topic == "/vehicle_7/dds/sent/v2v_detections" + o.topic_suffix) sent_detections.push_back(&msg);
  }
  ASSERT_EQ(json.size(), 17u);
  EXPECT_EQ(rec->messages.size(), 17u + 8u + 4u)
      << "and a FeatureFrame and a DetectionFrame sent per sweep, nothing received, the truth per sweep";
  // The ground truth the caller gave, one scene per sweep, in the vehicle's frame (the synthetic
  // processor senses no points: no point cloud).
  EXPECT_EQ(truth_frames, (std::vector<int>{0, 1, 2, 3}));
  ASSERT_EQ(truth.size(), 4u);
  EXPECT_NE(truth[0]->data.find("\"frame_id\":\"vehicle_7\""), std::string::npos) << truth[0]->data;
  EXPECT_NE(truth[0]->data.find("\"size\":{\"x\":4.5,\"y\":1.9,\"z\":1.5}"), std::string::npos) << truth[0]->data;
  for (const auto& [id, ch] : rec->channels) EXPECT_NE(ch.topic, "/vehicle_7/points");
  EXPECT_EQ(rec->channels.at(json[0]->channel_id).topic, "/run");
  EXPECT_EQ(json[0]->data, "{\"test\":1}");
  EXPECT_EQ(rec->channels.at(json[2]->channel_id).topic, "/vehicle_7/objects");
  EXPECT_EQ(json[2]->publish_time, static_cast<uint64_t>(starts[0]));
  EXPECT_NE(json[3]->data.find("\"frame\":0"), std::string::npos) << json[3]->data;
  auto fused = DetectionFrameFromJson(json[4]->data);
  ASSERT_TRUE(fused.ok()) << fused.status().message();
  EXPECT_EQ(fused->header.sender_id, 7u);
  EXPECT_EQ(fused->header.sweep_start_ns, starts[0]);
  ASSERT_EQ(sent_features.size(), 4u);
  ASSERT_EQ(sent_detections.size(), 4u);
  const mcap::Channel& fch = rec->channels.at(sent_features[0]->channel_id);
  EXPECT_EQ(fch.message_encoding, "cdr");
  EXPECT_EQ(fch.metadata.at("dds_topic"), "v2v_features" + o.topic_suffix);
  EXPECT_EQ(fch.metadata.at("direction"), "sent");
  EXPECT_EQ(fch.metadata.at("vehicle"), "7");
  EXPECT_EQ(rec->schemas.at(fch.schema_id).name, "v2v::FeatureFrame");
  EXPECT_EQ(rec->schemas.at(fch.schema_id).encoding, "omgidl");
  EXPECT_NE(rec->schemas.at(fch.schema_id).data.find("struct FeatureFrame"), std::string::npos);
  for (size_t k = 0; k < 4; ++k) {
    const std::string& b = sent_features[k]->data;
    auto f = DecodeCdr(TopicKind::kFeatureFrame, reinterpret_cast<const uint8_t*>(b.data()), b.size());
    ASSERT_TRUE(f.ok()) << f.status().message();
    const FeatureFrame& ff = std::get<FeatureFrame>(*f);
    EXPECT_EQ(ff.header.sender_id, 7u);
    EXPECT_EQ(ff.header.seq, k);
    EXPECT_EQ(ff.header.sweep_start_ns, starts[k]);
    EXPECT_EQ(ff.bitstream.size(), 1000u);
    const std::string& d = sent_detections[k]->data;
    auto det = DecodeCdr(TopicKind::kDetectionFrame, reinterpret_cast<const uint8_t*>(d.data()), d.size());
    ASSERT_TRUE(det.ok()) << det.status().message();
    EXPECT_EQ(std::get<DetectionFrame>(*det).header.sweep_start_ns, starts[k]);
  }
  std::remove(o.mcap_path.c_str());
}

TEST(VehicleNodeLiveTest, ASilentSensorWaitsUntilStop) {
  FakeLiveSource sensor(SimClock::WallNowNs() + 3'600'000'000'000, 50'000'000, 10);  // nothing for an hour
  auto node = VehicleNode::Create(LiveOptions("silent"), sensor, Synthetic());
  ASSERT_TRUE(node.ok()) << node.status().message();
  std::thread stopper([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    (*node)->Stop();
  });
  const auto summary = (*node)->Run();
  stopper.join();
  ASSERT_TRUE(summary.ok()) << summary.status().message();
  EXPECT_EQ(summary->sweeps, 0);
  EXPECT_TRUE(summary->stopped_early);
}

TEST(VehicleNodeLiveTest, AFailingSensorEndsTheRunWithItsError) {
  FakeLiveSource sensor(SimClock::WallNowNs(), 50'000'000, 10);
  sensor.FailAfter(2);
  auto node = VehicleNode::Create(LiveOptions("fail"), sensor, Synthetic());
  ASSERT_TRUE(node.ok()) << node.status().message();
  const auto summary = (*node)->Run();
  ASSERT_FALSE(summary.ok());
  EXPECT_NE(summary.status().message().find("driver gone"), std::string::npos);
}

TEST(VehicleNodeLiveTest, ALiveSensorRunsOnTheWallClockOnly) {
  FakeLiveSource sensor(0, 50'000'000, 10);
  NodeOptions o = LiveOptions("clock");
  o.time_scale = 0.5;
  auto node = VehicleNode::Create(o, sensor, Synthetic());
  ASSERT_FALSE(node.ok());
  EXPECT_NE(node.status().message().find("wall clock"), std::string::npos);
  o.time_scale = 1.0;
  o.epoch_unix_ns = 123;
  EXPECT_FALSE(VehicleNode::Create(o, sensor, Synthetic()).ok());
  o.epoch_unix_ns = 0;
  o.max_sweeps = -1;
  EXPECT_FALSE(VehicleNode::Create(o, sensor, Synthetic()).ok());
}

}  // namespace
}  // namespace v2v::runtime
