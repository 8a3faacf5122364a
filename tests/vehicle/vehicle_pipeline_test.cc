// The vehicle's pipeline in-process (no DDS): what each method sends, and that bad inputs
// which pass the runtime's format checks (they only fail to decode, or do not fit) are
// dropped with a counted reason and leave the fused output exactly as without them.
#include "vehicle/vehicle_pipeline.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "core/crc32c.h"
#include "perception/bev_grid.h"
#include "perception/own_footprint.h"
#include "sim/labels.h"
#include "vehicle/fleet_scorer.h"
#include "vehicle/sim_sensor_source.h"
#include "sim/scene.h"
#include "sim/sdv_selection.h"
#include "sim/sim_config.h"

namespace v2v::vehicle {
namespace {

using aggregation::Method;
using aggregation::MethodName;
using aggregation::MixedChoice;

PipelineOptions Options(Method m) {
  PipelineOptions o;
  o.method = m;
  o.backbone_weights = V2V_SOURCE_DIR "/deploy/models/pretrain/model.pt";
  o.fusion_weights = V2V_SOURCE_DIR "/deploy/models/delay/model.pt";
  o.codec_weights = V2V_SOURCE_DIR "/deploy/models/codec_joint/model.pt";
  o.lidar_weights = V2V_SOURCE_DIR "/deploy/models/lidar/model.pt";
  return o;
}

uint64_t Count(const std::vector<std::pair<std::string, uint64_t>>& v, const std::string& key) {
  for (const auto& [k, n] : v)
    if (k == key) return n;
  return 0;
}

class PipelineTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scene_ = new sim::Scene(sim::GenerateScene(sim::SimConfig(), 300000));
    sensor_ = SimSensorSource::Create(*scene_, scene_->recording_actor, 0, scene_->NumFrames())->release();
  }
  static void TearDownTestSuite() {
    delete sensor_;
    delete scene_;
  }
  static sim::Scene* scene_;
  static SimSensorSource* sensor_;  // the recording vehicle's
  const int frame_ = 6;
  int64_t Start() const { return scene_->SweepStart(scene_->recording_actor, frame_).ns(); }
  // A `receiver` pipeline of the recording vehicle fuses `m` from `sender` without a
  // rejection, and the message changes its output.
  void ExpectFusedAndChangesTheOutput(Method receiver, const runtime::AnyMessage& m, int sender) const {
    auto p = VehiclePipeline::Create(Options(receiver), *sensor_, perception::BevGrid(), scene_->recording_actor);
    ASSERT_TRUE(p.ok());
    ASSERT_TRUE((*p)->Produce(frame_, Start()).ok());
    auto alone = (*p)->Fuse(frame_, Start(), {});
    ASSERT_TRUE(alone.ok());
    runtime::FusedFrame f;
    f.sender = static_cast<uint32_t>(sender);
    f.message = &m;
    f.relative_pose.x = 8;
    auto fused = (*p)->Fuse(frame_, Start(), {f});
    ASSERT_TRUE(fused.ok()) << fused.status().message();
    EXPECT_TRUE((*p)->Rejections().empty()) << MethodName(receiver);
    bool changed = fused->detections.size() != alone->detections.size();
    for (size_t i = 0; !changed && i < alone->detections.size(); ++i) changed = fused->detections[i].score != alone->detections[i].score;
    EXPECT_TRUE(changed) << "a fused neighbour's features must change the output";
  }
};
sim::Scene* PipelineTest::scene_ = nullptr;
SimSensorSource* PipelineTest::sensor_ = nullptr;

TEST(FleetMethodTest, NamesRoundTripAndUnknownIsAnError) {
  for (size_t i = 0; i < std::size(aggregation::kMethods); ++i) {
    const aggregation::MethodInfo& info = aggregation::kMethods[i];
    EXPECT_EQ(static_cast<size_t>(info.method), i) << "kMethods is in enum order";
    auto m = aggregation::ParseMethod(info.name);
    ASSERT_TRUE(m.ok()) << info.name;
    EXPECT_STREQ(aggregation::MethodName(*m), info.name);
  }
  const auto bad = aggregation::ParseMethod("v2vnet+zip");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("v2vnet+quant8"), std::string::npos) << "the error lists the methods";
}

TEST(FleetMethodTest, MixedChoiceSplitsSendersIntoThirds) {
  int n[6] = {};
  for (int actor = 0; actor < 30; ++actor)
    for (int frame = 0; frame < 20; ++frame) ++n[static_cast<int>(MixedChoice(300000, actor, frame))];
  for (Method m : {Method::kLidar, Method::kV2VNetCodec, Method::kOutput}) {
    EXPECT_GT(n[static_cast<int>(m)], 150) << MethodName(m);
    EXPECT_LT(n[static_cast<int>(m)], 250) << MethodName(m);
  }
  EXPECT_EQ(n[static_cast<int>(Method::kLidar)] + n[static_cast<int>(Method::kV2VNetCodec)] +
                n[static_cast<int>(Method::kOutput)],
            600)
      << "a mixed vehicle sends LiDAR, learned-coded features or outputs, nothing else";
  // Fixed per vehicle and frame, but not per vehicle: one vehicle changes what it sends.
  std::set<Method> over_frames;
  for (int frame = 0; frame < 20; ++frame) over_frames.insert(MixedChoice(300000, 7, frame));
  EXPECT_GE(over_frames.size(), 2u);
}

TEST(FleetMethodTest, DetectionsSurviveTheWireFormat) {
  perception::ScoredDetection d;
  d.box = RotatedBox{Eigen::Vector2d(12.25, -3.5), 4.5, 1.9, 0.3};
  d.score = 0.8;
  for (int i = 0; i < kNumWaypoints; ++i) d.forecast.waypoints[static_cast<size_t>(i)] = Eigen::Vector2d(12.25 + i, -3.5 - 0.5 * i);
  const perception::ScoredDetection back = aggregation::FromWire(aggregation::ToWire(d));
  EXPECT_NEAR((back.box.center - d.box.center).norm(), 0, 1e-5);
  EXPECT_NEAR(back.box.heading, 0.3, 1e-6);
  EXPECT_NEAR(back.score, 0.8, 1e-6);
  EXPECT_NEAR((back.forecast.waypoints[5] - d.forecast.waypoints[5]).norm(), 0, 1e-5);
}

TEST_F(PipelineTest, MissingWeightsAreAClearError) {
  PipelineOptions o = Options(Method::kV2VNetCodec);
  o.codec_weights = "/nonexistent/codec.pt";
  auto p = VehiclePipeline::Create(o, *sensor_, perception::BevGrid(), scene_->recording_actor);
  ASSERT_FALSE(p.ok());
  EXPECT_NE(p.status().message().find("/nonexistent/codec.pt"), std::string::npos) << p.status().message();
}

// With a fusion window longer than the sweep period (the fleet's default) the next sweep's
// Produce comes before this sweep's deadline: each sweep is still perceived once, and fuses
// what it would have fused in order.
TEST_F(PipelineTest, ASweepIsPerceivedOnceWhenTheNextIsProducedBeforeItsDeadline) {
  const int64_t period = 100'000'000;
  auto in_order = VehiclePipeline::Create(Options(Method::kOutput), *sensor_, perception::BevGrid(), scene_->recording_actor);
  auto interleaved = VehiclePipeline::Create(Options(Method::kOutput), *sensor_, perception::BevGrid(), scene_->recording_actor);
  ASSERT_TRUE(in_order.ok() && interleaved.ok());
  std::vector<runtime::DetectionFrame> a, b;
  for (int k = frame_; k < frame_ + 3; ++k) {
    ASSERT_TRUE((*in_order)->Produce(k, Start() + (k - frame_) * period).ok());
    a.push_back(*(*in_order)->Fuse(k, Start() + (k - frame_) * period, {}));
  }
  ASSERT_TRUE((*interleaved)->Produce(frame_, Start()).ok());
  for (int k = frame_; k < frame_ + 3; ++k) {
    if (k + 1 < frame_ + 3) {
      ASSERT_TRUE((*interleaved)->Produce(k + 1, Start() + (k + 1 - frame_) * period).ok());
    }
    b.push_back(*(*interleaved)->Fuse(k, Start() + (k - frame_) * period, {}));
  }
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].detections.size(), b[i].detections.size()) << i;
    for (size_t d = 0; d < a[i].detections.size(); ++d) EXPECT_EQ(a[i].detections[d].x, b[i].detections[d].x);
  }
  for (const auto* p : {&*in_order, &*interleaved}) {
    EXPECT_EQ(Count((*p)->StageRuns(), "backbone"), 3u) << "one backbone pass per sweep";
    EXPECT_EQ(Count((*p)->StageRuns(), "head"), 3u) << "an output vehicle's own detections once per sweep";
  }
}

// Create runs one warm-up sweep on a synthetic scene (the one-time costs before the run):
// for every method it succeeds (a failure is reported on stderr and the node goes on), leaves
// no trace in what the run reports — no stage ran, nothing was rejected — and the first real
// sweep runs as a fresh vehicle's would.
TEST_F(PipelineTest, TheWarmUpSweepLeavesNoTraceInTheRun) {
  for (Method m : {Method::kNoFusion, Method::kOutput, Method::kLidar, Method::kV2VNetCodec, Method::kMixed}) {
    testing::internal::CaptureStderr();
    auto p = VehiclePipeline::Create(Options(m), *sensor_, perception::BevGrid(), scene_->recording_actor);
    const std::string err = testing::internal::GetCapturedStderr();
    ASSERT_TRUE(p.ok()) << aggregation::MethodName(m) << ": " << p.status();
    EXPECT_EQ(err.find("warm-up"), std::string::npos) << aggregation::MethodName(m) << ": " << err;
    for (const auto& [stage, runs] : (*p)->StageRuns()) EXPECT_EQ(runs, 0u) << aggregation::MethodName(m) << " " << stage;
    for (const auto& [stage, ms] : (*p)->StageCpuMs()) EXPECT_EQ(ms, 0.0) << aggregation::MethodName(m) << " " << stage;
    EXPECT_TRUE((*p)->Rejections().empty()) << aggregation::MethodName(m);
    ASSERT_TRUE((*p)->Produce(frame_, Start()).ok());
    ASSERT_TRUE((*p)->Fuse(frame_, Start(), {}).ok());
    EXPECT_EQ(Count((*p)->StageRuns(), "backbone"), 1u) << aggregation::MethodName(m);
  }
}

// Before the link model: a feature message this receiver could never fuse is refused — one
// of another shape, or longer than the learned codec can produce for its shape.
TEST_F(PipelineTest, FeatureMessagesItCouldNeverFuseAreRefusedOnArrival) {
  auto p = VehiclePipeline::Create(Options(Method::kV2VNetCodec), *sensor_, perception::BevGrid(), scene_->recording_actor);
  ASSERT_TRUE(p.ok()) << p.status().message();
  auto out = (*p)->Produce(frame_, Start());
  ASSERT_TRUE(out.ok());
  runtime::FeatureFrame genuine = std::get<runtime::FeatureFrame>(*out);
  EXPECT_EQ((*p)->Admit(runtime::AnyMessage(genuine)), runtime::RejectReason::kNone);
  runtime::FeatureFrame big = genuine;
  big.bitstream.assign(1'000'000, 0x5a);
  EXPECT_EQ((*p)->Admit(runtime::AnyMessage(big)), runtime::RejectReason::kTooLarge);
  runtime::FeatureFrame other_shape = genuine;
  other_shape.height /= 2;
  EXPECT_EQ((*p)->Admit(runtime::AnyMessage(other_shape)), runtime::RejectReason::kBadShape);
  // Receivers that fuse no features leave feature messages to Fuse's counters.
  auto output = VehiclePipeline::Create(Options(Method::kOutput), *sensor_, perception::BevGrid(), scene_->recording_actor);
  ASSERT_TRUE(output.ok());
  EXPECT_EQ((*output)->Admit(runtime::AnyMessage(big)), runtime::RejectReason::kNone);
}

TEST_F(PipelineTest, EachMethodSendsItsMessageKind) {
  struct Case {
    Method method;
    size_t kind;  // OutgoingMessage index
  };
  for (const Case& c : {Case{Method::kNoFusion, 0}, Case{Method::kOutput, 3}, Case{Method::kLidar, 2},
                        Case{Method::kV2VNet, 1}, Case{Method::kV2VNetCodec, 1},
                        Case{Method::kV2VNetQuant8, 1}}) {
    auto p = VehiclePipeline::Create(Options(c.method), *sensor_, perception::BevGrid(), scene_->recording_actor);
    ASSERT_TRUE(p.ok()) << p.status().message();
    auto out = (*p)->Produce(frame_, Start());
    ASSERT_TRUE(out.ok()) << out.status().message();
    EXPECT_EQ(out->index(), c.kind) << MethodName(c.method);
    if (const auto* d = std::get_if<runtime::DetectionFrame>(&*out)) {  // the boxes above the send threshold
      EXPECT_FALSE(d->detections.empty());
      for (const runtime::Detection& x : d->detections) EXPECT_GE(x.score, static_cast<float>(aggregation::kOutputSendMinScore));
    }
    if (const auto* f = std::get_if<runtime::FeatureFrame>(&*out)) {
      const perception::BevGrid g;
      EXPECT_EQ(f->height, static_cast<uint32_t>(g.OutRows()));
      EXPECT_EQ(f->width, static_cast<uint32_t>(g.OutCols()));
      const size_t raw_bytes = size_t{f->channels} * f->height * f->width * 4;
      if (c.method == Method::kV2VNet) {
        EXPECT_EQ(f->bitstream.size(), raw_bytes);
      }
      if (c.method == Method::kV2VNetCodec) {
        EXPECT_LT(f->bitstream.size(), 20'000u) << "learned codec: a few KB";
      }
      if (c.method == Method::kV2VNetQuant8) {
        EXPECT_GT(f->bitstream.size(), 20'000u) << "8 bits + zstd: tens of KB";
        EXPECT_LT(f->bitstream.size(), raw_bytes / 4) << "at least the 4x of 8-bit quantisation";
        EXPECT_EQ(f->codec_id, static_cast<uint16_t>(runtime::FeatureCodecId::kQuantZstd));
      }
    }
    if (const auto* l = std::get_if<runtime::LidarFrame>(&*out)) {
      EXPECT_GT(l->num_points, 10'000u);
    }
    auto fused = (*p)->Fuse(frame_, Start(), {});
    ASSERT_TRUE(fused.ok());
    EXPECT_GT(fused->detections.size(), 0u) << "the recording vehicle sees cars around it";
  }
}

TEST_F(PipelineTest, UndecodableInputsAreCountedAndDoNotChangeTheOutput) {
  auto p = VehiclePipeline::Create(Options(Method::kMixed), *sensor_, perception::BevGrid(), scene_->recording_actor);
  ASSERT_TRUE(p.ok()) << p.status().message();
  ASSERT_TRUE((*p)->Produce(frame_, Start()).ok());
  auto clean = (*p)->Fuse(frame_, Start(), {});
  ASSERT_TRUE(clean.ok());

  const perception::BevGrid g;
  runtime::FeatureFrame garbage_learned;
  garbage_learned.codec_id = static_cast<uint16_t>(runtime::FeatureCodecId::kLearnedHyperprior);
  garbage_learned.channels = 64, garbage_learned.height = static_cast<uint32_t>(g.OutRows()),
  garbage_learned.width = static_cast<uint32_t>(g.OutCols());
  garbage_learned.bitstream.assign(3000, 0xA5);
  runtime::FeatureFrame wrong_shape = garbage_learned;
  wrong_shape.channels = 32;
  runtime::FeatureFrame not_finite;
  not_finite.codec_id = static_cast<uint16_t>(runtime::FeatureCodecId::kRawFloat32);
  not_finite.channels = 64, not_finite.height = garbage_learned.height, not_finite.width = garbage_learned.width;
  not_finite.bitstream.assign(size_t{64} * not_finite.height * not_finite.width * 4, 0xFF);  // NaN
  runtime::LidarFrame garbage_lidar;
  garbage_lidar.codec_id = static_cast<uint16_t>(runtime::LidarCodecId::kDraco);
  garbage_lidar.num_points = 1000;
  garbage_lidar.payload.assign(5000, 0x3C);
  std::vector<runtime::AnyMessage> messages = {garbage_learned, wrong_shape, not_finite, garbage_lidar};
  std::vector<runtime::FusedFrame> inputs;
  uint32_t sender = 1000;
  for (runtime::AnyMessage& m : messages) {
    runtime::FusedFrame f;
    f.sender = sender++;
    f.relative_pose.x = 5;
    f.message = &m;
    inputs.push_back(f);
  }
  auto fused = (*p)->Fuse(frame_, Start(), inputs);
  ASSERT_TRUE(fused.ok()) << fused.status().message();
  const auto rej = (*p)->Rejections();
  EXPECT_EQ(Count(rej, "feature_decode"), 1u);
  EXPECT_EQ(Count(rej, "feature_shape"), 1u);
  EXPECT_EQ(Count(rej, "feature_not_finite"), 1u);
  EXPECT_EQ(Count(rej, "lidar_decode"), 1u);
  ASSERT_EQ(fused->detections.size(), clean->detections.size());
  for (size_t i = 0; i < clean->detections.size(); ++i) {
    EXPECT_EQ(fused->detections[i].x, clean->detections[i].x);
    EXPECT_EQ(fused->detections[i].score, clean->detections[i].score);
  }
}

// Another vehicle's 8-bit + zstd features are fused (by a v2vnet+codec receiver too: the
// baseline codec needs no model), and change the output.
TEST_F(PipelineTest, Quant8FeaturesOfAnotherVehicleAreFused) {
  const sim::Scene& scene = *scene_;
  const std::vector<int> near = sim::CandidatesAt(scene, frame_);  // moving, within 70 m of the ego
  ASSERT_FALSE(near.empty());
  const int other = near.front();
  auto other_sensor = SimSensorSource::Create(scene, other, 0, scene.NumFrames());
  ASSERT_TRUE(other_sensor.ok());
  auto sender = VehiclePipeline::Create(Options(Method::kV2VNetQuant8), **other_sensor, perception::BevGrid(), other);
  ASSERT_TRUE(sender.ok()) << sender.status().message();
  const int64_t their_start = scene.SweepStart(other, frame_).ns();
  auto sent = (*sender)->Produce(frame_, their_start);
  ASSERT_TRUE(sent.ok()) << sent.status().message();
  ASSERT_EQ(sent->index(), 1u);
  runtime::AnyMessage m = std::get<runtime::FeatureFrame>(*sent);
  for (Method receiver : {Method::kV2VNetQuant8, Method::kV2VNetCodec}) ExpectFusedAndChangesTheOutput(receiver, m, other);
}

// A sender under the one-packet rate target (--codec-budget 1398) sends the learned codec's
// sparse form within it; a receiver without a budget fuses it like any learned message.
TEST_F(PipelineTest, ARateTargetedSenderFitsOnePacketAndIsFused) {
  const sim::Scene& scene = *scene_;
  const std::vector<int> near = sim::CandidatesAt(scene, frame_);
  ASSERT_FALSE(near.empty());
  const int other = near.front();
  auto other_sensor = SimSensorSource::Create(scene, other, 0, scene.NumFrames());
  ASSERT_TRUE(other_sensor.ok());
  PipelineOptions targeted = Options(Method::kV2VNetCodec);
  targeted.codec_budget_bytes = 1398;
  auto sender = VehiclePipeline::Create(targeted, **other_sensor, perception::BevGrid(), other);
  ASSERT_TRUE(sender.ok()) << sender.status().message();
  auto sent = (*sender)->Produce(frame_, scene.SweepStart(other, frame_).ns());
  ASSERT_TRUE(sent.ok()) << sent.status().message();
  const auto& feature = std::get<runtime::FeatureFrame>(*sent);
  EXPECT_EQ(feature.codec_id, static_cast<uint16_t>(runtime::FeatureCodecId::kLearnedSparse));
  EXPECT_LE(feature.bitstream.size(), 1398u);
  ExpectFusedAndChangesTheOutput(Method::kV2VNetCodec, feature, other);

  // Cells the sender's own detections cover first (Where2comm's selection): another message
  // within the same budget, fused alike; without a budget the setting is refused.
  PipelineOptions objects_first = targeted;
  objects_first.codec_object_score = 0.3;
  auto ranked_sender = VehiclePipeline::Create(objects_first, **other_sensor, perception::BevGrid(), other);
  ASSERT_TRUE(ranked_sender.ok()) << ranked_sender.status().message();
  auto ranked = (*ranked_sender)->Produce(frame_, scene.SweepStart(other, frame_).ns());
  ASSERT_TRUE(ranked.ok()) << ranked.status().message();
  const auto& ranked_feature = std::get<runtime::FeatureFrame>(*ranked);
  EXPECT_EQ(ranked_feature.codec_id, static_cast<uint16_t>(runtime::FeatureCodecId::kLearnedSparse));
  EXPECT_LE(ranked_feature.bitstream.size(), 1398u);
  EXPECT_NE(ranked_feature.bitstream, feature.bitstream);
  ExpectFusedAndChangesTheOutput(Method::kV2VNetCodec, ranked_feature, other);
  objects_first.codec_budget_bytes = 0;
  auto refused = VehiclePipeline::Create(objects_first, **other_sensor, perception::BevGrid(), other);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find("--codec-budget"), std::string::npos) << refused.status().message();
}

// The sensor seam carries everything the pipeline senses: the same sweeps replayed from
// memory (as a live or recorded source would hand them over) give the same bitstreams and
// the same detections, bit for bit.
TEST_F(PipelineTest, ARecordedSensorGivesWhatTheSimulatorGives) {
  const int64_t period = sensor_->SweepPeriodNs();
  const int past = perception::BevGrid().past_sweeps;
  std::vector<runtime::SweepSlot> slots;
  std::vector<runtime::SensorSweep> sweeps;
  for (int k = frame_; k < frame_ + 2; ++k) slots.push_back({k, Start() + (k - frame_) * period});
  for (int64_t t = Start() - (past - 1) * period; t <= slots.back().start_ns; t += period) sweeps.push_back(*sensor_->Sweep(t));
  runtime::RecordedSensorSource recorded(period, slots, sweeps, sensor_->EgoFootprint());
  auto live = VehiclePipeline::Create(Options(Method::kV2VNetCodec), *sensor_, perception::BevGrid(), scene_->recording_actor);
  auto replay = VehiclePipeline::Create(Options(Method::kV2VNetCodec), recorded, perception::BevGrid(), scene_->recording_actor);
  ASSERT_TRUE(live.ok() && replay.ok());
  for (const runtime::SweepSlot& slot : slots) {
    auto a = (*live)->Produce(slot.frame, slot.start_ns);
    auto b = (*replay)->Produce(slot.frame, slot.start_ns);
    ASSERT_TRUE(a.ok() && b.ok());
    EXPECT_EQ(std::get<runtime::FeatureFrame>(*a).bitstream, std::get<runtime::FeatureFrame>(*b).bitstream) << slot.frame;
    auto da = (*live)->Fuse(slot.frame, slot.start_ns, {});
    auto db = (*replay)->Fuse(slot.frame, slot.start_ns, {});
    ASSERT_TRUE(da.ok() && db.ok());
    ASSERT_EQ(da->detections.size(), db->detections.size());
    ASSERT_FALSE(da->detections.empty());
    for (size_t i = 0; i < da->detections.size(); ++i) {
      EXPECT_EQ(da->detections[i].x, db->detections[i].x);
      EXPECT_EQ(da->detections[i].score, db->detections[i].score);
    }
  }
}

// A live source at start-up has no past sweeps: they count as empty, not as an error; a
// missing current sweep is an error the node reports.
TEST_F(PipelineTest, MissingPastSweepsAreEmptyAndAMissingCurrentSweepIsAnError) {
  const int64_t period = sensor_->SweepPeriodNs();
  runtime::RecordedSensorSource only_now(period, {{frame_, Start()}}, {*sensor_->Sweep(Start())}, sensor_->EgoFootprint());
  auto p = VehiclePipeline::Create(Options(Method::kV2VNetCodec), only_now, perception::BevGrid(), scene_->recording_actor);
  ASSERT_TRUE(p.ok());
  EXPECT_TRUE((*p)->Produce(frame_, Start()).ok());
  EXPECT_TRUE((*p)->Fuse(frame_, Start(), {}).ok());
  const auto later = (*p)->Produce(frame_ + 1, Start() + period);
  ASSERT_FALSE(later.ok());
  EXPECT_EQ(later.status().code(), StatusCode::kNotFound) << later.status().message();
}

TEST_F(PipelineTest, NoFusionIgnoresWhatItHears) {
  auto p = VehiclePipeline::Create(Options(Method::kNoFusion), *sensor_, perception::BevGrid(), scene_->recording_actor);
  ASSERT_TRUE(p.ok());
  auto sent = (*p)->Produce(frame_, Start());
  ASSERT_TRUE(sent.ok());
  EXPECT_EQ(sent->index(), 0u) << "sends nothing";
  runtime::AnyMessage m = runtime::DetectionFrame{};
  runtime::FusedFrame f;
  f.message = &m;
  ASSERT_TRUE((*p)->Fuse(frame_, Start(), {f}).ok());
  EXPECT_EQ(Count((*p)->Rejections(), "no_fusion"), 1u);
}

// A sender 8 m ahead reports, among others, a box that lands on the receiver: the receiver's
// published DetectionFrame never contains it, and the box the sender put 10 m beside the
// receiver gets through.
TEST_F(PipelineTest, ASendersBoxOnTheReceiverIsNeverPublished) {
  auto p = VehiclePipeline::Create(Options(Method::kOutput), *sensor_, perception::BevGrid(), scene_->recording_actor);
  ASSERT_TRUE(p.ok()) << p.status().message();
  ASSERT_TRUE((*p)->Produce(frame_, Start()).ok());
  const RotatedBox own = sim::OwnFootprint(*scene_, scene_->recording_actor);
  perception::ScoredDetection on_me, beside_me;
  on_me.box = RotatedBox{{-8.0, 0.0}, own.length, own.width, 0.0};
  on_me.score = 0.999;
  beside_me.box = RotatedBox{{-8.0, 10.0}, 4.5, 1.9, 0.0};
  beside_me.score = 0.998;
  for (int w = 0; w < kNumWaypoints; ++w) {
    on_me.forecast.waypoints[static_cast<size_t>(w)] = on_me.box.center;
    beside_me.forecast.waypoints[static_cast<size_t>(w)] = beside_me.box.center;
  }
  runtime::DetectionFrame sent;
  sent.detections = {aggregation::ToWire(on_me), aggregation::ToWire(beside_me)};
  runtime::AnyMessage m = sent;
  runtime::FusedFrame f;
  f.sender = 1000;
  f.relative_pose.x = 8;
  f.message = &m;
  auto fused = (*p)->Fuse(frame_, Start(), {f});
  ASSERT_TRUE(fused.ok()) << fused.status().message();
  bool beside = false;
  for (const runtime::Detection& d : fused->detections) {
    EXPECT_FALSE(perception::OnOwnFootprint(own, aggregation::FromWire(d).box)) << "published a box on the receiver at " << d.x << ", " << d.y;
    beside = beside || (std::abs(d.x) < 1e-4 && std::abs(d.y - 10.0) < 1e-4 && d.score > 0.99f);
  }
  EXPECT_TRUE(beside) << "the sender's other box is fused";
}

// The fleet's scorer ignores the receiver itself: a confident box on it is no false positive.
TEST(FleetScorerTest, ABoxOnTheReceiverIsNoFalsePositive) {
  const sim::Scene scene = sim::GenerateScene(sim::SimConfig(), 300000);
  const uint32_t ego = static_cast<uint32_t>(scene.recording_actor);
  const int frame = 40;
  const sim::FrameLabels labels = sim::LabelFrame(scene, frame, static_cast<int>(ego), {static_cast<int>(ego)});
  ASSERT_FALSE(labels.objects.empty());
  runtime::DetectionFrame perfect;  // every object, exactly
  for (const sim::ObjectLabel& o : labels.objects) {
    perception::ScoredDetection d;
    d.box = o.box;
    d.forecast = o.future;
    d.score = 0.5;
    perfect.detections.push_back(aggregation::ToWire(d));
  }
  runtime::DetectionFrame with_self = perfect;
  perception::ScoredDetection self;
  self.box = labels.ego_box;
  self.score = 0.99;
  for (auto& w : self.forecast.waypoints) w = self.box.center;
  with_self.detections.insert(with_self.detections.begin(), aggregation::ToWire(self));
  const FleetScore a = ScoreFleet(scene, {ego}, frame, 1, {{{ego, static_cast<uint64_t>(frame)}, perfect}});
  const FleetScore b = ScoreFleet(scene, {ego}, frame, 1, {{{ego, static_cast<uint64_t>(frame)}, with_self}});
  EXPECT_NEAR(a.all.ap50.ap, 1.0, 1e-9);
  EXPECT_NEAR(b.all.ap50.ap, 1.0, 1e-9) << "the box on the receiver counted as a false positive";
  EXPECT_NEAR(b.all.ap70.ap, 1.0, 1e-9);
  EXPECT_EQ(b.all.ap50.num_detections, a.all.ap50.num_detections);
}

// Two runs of one scenario, paired over the frames both scored: a run that finds every object
// leads one that misses half of them on every other frame, with an interval away from 0; a run
// against itself differs by exactly 0; runs with no frame in common are an error.
TEST(FleetScorerTest, TwoRunsArePairedOverTheFramesBothScored) {
  const sim::Scene scene = sim::GenerateScene(sim::SimConfig(), 300000);
  const uint32_t ego = static_cast<uint32_t>(scene.recording_actor);
  const int first = 40, n = 8;
  std::map<FrameKey, runtime::DetectionFrame> full, partial;
  for (int k = first; k < first + n; ++k) {
    const sim::FrameLabels labels = sim::LabelFrame(scene, k, static_cast<int>(ego), {static_cast<int>(ego)});
    runtime::DetectionFrame all, some;
    for (size_t i = 0; i < labels.objects.size(); ++i) {
      perception::ScoredDetection d;
      d.box = labels.objects[i].box;
      d.forecast = labels.objects[i].future;
      d.score = 0.5 + 0.01 * static_cast<double>(i % 10);
      all.detections.push_back(aggregation::ToWire(d));
      if (k % 2 == 0 || i % 2 == 0) some.detections.push_back(aggregation::ToWire(d));
    }
    full[{ego, static_cast<uint64_t>(k)}] = all;
    if (k != first + 3) partial[{ego, static_cast<uint64_t>(k)}] = some;  // one frame the other run never scored
  }
  const FleetScore a = ScoreFleet(scene, {ego}, first, n, full);
  const FleetScore b = ScoreFleet(scene, {ego}, first, n, partial);
  ASSERT_EQ(a.frames.size(), static_cast<size_t>(n));
  ASSERT_EQ(b.frames.size(), static_cast<size_t>(n - 1));
  int common = 0;
  const auto diffs = PairedFleetDifferences(a, b, {200, 7}, &common);
  ASSERT_TRUE(diffs.ok()) << diffs.status().message();
  EXPECT_EQ(common, n - 1);
  bool saw_ap70 = false;
  for (const perception::PairedDifference& d : *diffs) {
    if (d.metric != "ap70") continue;
    saw_ap70 = true;
    EXPECT_GT(d.observed, 5.0) << "percentage points";
    EXPECT_GT(d.ci95_lo, 0.0);
  }
  EXPECT_TRUE(saw_ap70);
  const auto same = PairedFleetDifferences(a, a, {200, 7});
  ASSERT_TRUE(same.ok());
  for (const perception::PairedDifference& d : *same) {
    EXPECT_EQ(d.observed, 0.0) << d.metric;
    EXPECT_EQ(d.ci95_lo, 0.0) << d.metric;
    EXPECT_EQ(d.ci95_hi, 0.0) << d.metric;
  }
  EXPECT_FALSE(PairedFleetDifferences(a, FleetScore{}, {200, 7}).ok());
}

}  // namespace
}  // namespace v2v::vehicle
