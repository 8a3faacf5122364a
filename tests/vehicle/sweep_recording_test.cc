// Sweep recordings: what V2V-Sim's sensor gives a node, written to disk and replayed, is exactly
// the same (points bit for bit, poses to the last bit); a malformed recording is a clear error.
#include "vehicle/sweep_recording.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>

#include "sim/labels.h"
#include "sim/sim_config.h"
#include "vehicle/sim_sensor_source.h"

namespace v2v::vehicle {
namespace {

namespace fs = std::filesystem;

class SweepRecordingTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("v2v_sweep_rec_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  void WriteIndex(const std::string& text) {
    fs::create_directories(dir_);
    std::ofstream(dir_ / "sweeps.txt") << text;
  }
  fs::path dir_;
};

TEST_F(SweepRecordingTest, RecordedSimSweepsReplayExactlyAsTheSimSensorGivesThem) {
  const sim::Scene scene = sim::GenerateScene(sim::SimConfig(), 300000);
  const int actor = scene.recording_actor;
  auto recorded = RecordSimSweeps(scene, actor, 3, 2, 2, 1);
  ASSERT_TRUE(recorded.ok()) << recorded.status().message();
  ASSERT_EQ(recorded->sweeps.size(), 4u);
  ASSERT_TRUE(WriteSweepRecording(dir_.string(), *recorded).ok());
  EXPECT_FALSE(WriteSweepRecording(dir_.string(), *recorded).ok()) << "a recording is never overwritten";
  auto read = ReadSweepRecording(dir_.string());
  ASSERT_TRUE(read.ok()) << read.status().message();
  EXPECT_EQ(read->schedule_from, 3);
  const RotatedBox own = sim::OwnFootprint(scene, actor);
  EXPECT_EQ(read->length, own.length);
  EXPECT_EQ(read->width, own.width);

  auto sim = SimSensorSource::Create(scene, actor, 1, 4, 1);
  ASSERT_TRUE(sim.ok());
  const std::unique_ptr<runtime::RecordedSensorSource> replay = ReplaySource(std::move(*read));
  EXPECT_EQ(replay->SweepPeriodNs(), (*sim)->SweepPeriodNs());
  ASSERT_EQ(replay->Schedule().size(), 2u) << "frames 1 and 2 are history only";
  EXPECT_EQ(replay->Schedule()[0].frame, 3);
  EXPECT_EQ(replay->Schedule()[0].start_ns, (*sim)->Schedule()[2].start_ns);
  for (const runtime::SweepSlot& slot : (*sim)->Schedule()) {
    auto want = (*sim)->Sweep(slot.start_ns);
    auto got = replay->Sweep(slot.start_ns);
    ASSERT_TRUE(want.ok() && got.ok()) << "frame " << slot.frame;
    EXPECT_EQ(got->start_ns, want->start_ns);
    EXPECT_EQ(got->pose.x(), want->pose.x());
    EXPECT_EQ(got->pose.y(), want->pose.y());
    EXPECT_EQ(got->pose.heading(), want->pose.heading());
    ASSERT_EQ(got->points.size(), want->points.size());
    ASSERT_GT(got->points.size(), 1000u);
    EXPECT_EQ(std::memcmp(got->points.data(), want->points.data(), got->points.size() * sizeof(runtime::SensorPoint)), 0)
        << "frame " << slot.frame;
  }
  EXPECT_EQ(replay->EgoPose(replay->Schedule()[1].start_ns).x(), (*sim)->EgoPose((*sim)->Schedule()[3].start_ns).x());
}

// `--prerender`: every sweep the pipeline asks for — each scheduled start and its history,
// s - k * period, before frame 0 too, also at a frame rate whose period does not divide a
// second — is the live sensor's bit for bit, and so are the schedule and the ego pose (the
// live one's, not a recorded sweep's re-rounded pose). A start never cast is cast live.
TEST_F(SweepRecordingTest, APrerenderedSimSensorGivesWhatCastingLiveGives) {
  for (int hz : {10, 3}) {
    sim::SimConfig config;
    config.snippet.frame_rate_hz = hz;
    const sim::Scene scene = sim::GenerateScene(config, 300000);
    const int actor = scene.recording_actor, past = 3;
    auto live = SimSensorSource::Create(scene, actor, 0, 4, 1);
    auto pre = PrerenderedSimSensor::Create(std::move(SimSensorSource::Create(scene, actor, 0, 4, 1)).value(), past);
    ASSERT_TRUE(live.ok() && pre.ok()) << hz;
    // At 10 Hz: four starts and two before frame 0. At 3 Hz the period (333 333 333 ns) does
    // not divide the frame times, so a start minus a period is not the previous start: more.
    if (hz == 10) {
      EXPECT_EQ((*pre)->sweeps_cast(), 4u + past - 1);
    } else {
      EXPECT_GT((*pre)->sweeps_cast(), 4u + past - 1);
    }
    ASSERT_EQ((*pre)->Schedule().size(), (*live)->Schedule().size());
    const int64_t period = (*live)->SweepPeriodNs();
    std::set<int64_t> asked;
    for (size_t i = 0; i < (*live)->Schedule().size(); ++i) {
      const int64_t start = (*live)->Schedule()[i].start_ns;
      EXPECT_EQ((*pre)->Schedule()[i].start_ns, start);
      const Se2 got_pose = (*pre)->EgoPose(start);
      const Se2 want_pose = (*live)->EgoPose(start);
      EXPECT_EQ(got_pose.x(), want_pose.x());
      EXPECT_EQ(got_pose.y(), want_pose.y());
      EXPECT_EQ(got_pose.heading(), want_pose.heading()) << hz << " Hz, slot " << i;
      for (int k = 0; k < past; ++k) {
        if (!asked.insert(start - k * period).second) continue;  // the pipeline keeps what it was given
        auto got = (*pre)->Sweep(start - k * period);
        auto want = (*live)->Sweep(start - k * period);
        ASSERT_TRUE(got.ok() && want.ok()) << hz << " Hz, slot " << i << ", k " << k;
        EXPECT_EQ(got->start_ns, want->start_ns);
        EXPECT_EQ(got->pose.heading(), want->pose.heading());
        ASSERT_EQ(got->points.size(), want->points.size()) << hz << " Hz, slot " << i << ", k " << k;
        EXPECT_EQ(std::memcmp(got->points.data(), want->points.data(), got->points.size() * sizeof(runtime::SensorPoint)), 0);
      }
    }
    for (int64_t start : {(*live)->Schedule()[1].start_ns + period / 3, (*live)->Schedule()[2].start_ns}) {
      auto again = (*pre)->Sweep(start);  // never cast, or handed out already: cast live
      auto want = (*live)->Sweep(start);
      ASSERT_TRUE(again.ok() && want.ok());
      ASSERT_EQ(again->points.size(), want->points.size());
      EXPECT_GT(again->points.size(), 1000u);
    }
  }
  EXPECT_FALSE(PrerenderedSimSensor::Create(nullptr, 5).ok());
}

// What a node senses, recorded as it reads it (history sweeps first read out of order), replays
// as the same sweeps with the same schedule.
TEST_F(SweepRecordingTest, ARecordingSensorWritesWhatTheNodeReadsForReplay) {
  const sim::Scene scene = sim::GenerateScene(sim::SimConfig(), 300000);
  auto sim = SimSensorSource::Create(scene, scene.recording_actor, 2, 2, 1);
  ASSERT_TRUE(sim.ok());
  auto recorder = RecordingSensorSource::Create(**sim, dir_.string());
  ASSERT_TRUE(recorder.ok()) << recorder.status().message();
  const int64_t period = (*sim)->SweepPeriodNs();
  const int64_t s2 = (*sim)->Schedule()[0].start_ns, s3 = (*sim)->Schedule()[1].start_ns;
  for (int64_t t : {s2, s2 - period, s3}) ASSERT_TRUE((*recorder)->Sweep(t).ok());  // as a pipeline reads: now, then history
  EXPECT_TRUE((*recorder)->record_status().ok());
  EXPECT_TRUE((*recorder)->Rejections().empty());
  EXPECT_FALSE(RecordingSensorSource::Create(**sim, dir_.string()).ok()) << "never over an existing recording";
  auto read = ReadSweepRecording(dir_.string());
  ASSERT_TRUE(read.ok()) << read.status().message();
  EXPECT_EQ(read->schedule_from, 2);
  ASSERT_EQ(read->sweeps.size(), 3u);
  EXPECT_EQ(read->sweeps[0].first, 1) << "the history sweep: the frame its start implies";
  EXPECT_EQ(read->sweeps[2].first, 3);
  EXPECT_EQ(read->sweeps[0].second.start_ns, s2 - period);
  auto want = (*sim)->Sweep(s3);
  ASSERT_TRUE(want.ok());
  ASSERT_EQ(read->sweeps[2].second.points.size(), want->points.size());
  EXPECT_EQ(std::memcmp(read->sweeps[2].second.points.data(), want->points.data(), want->points.size() * sizeof(runtime::SensorPoint)), 0);
  EXPECT_EQ(ReplaySource(std::move(*read))->Schedule().size(), 2u);
}

TEST_F(SweepRecordingTest, MalformedRecordingsAreClearErrors) {
  auto expect_error = [&](const std::string& index, const std::string& what) {
    WriteIndex(index);
    auto r = ReadSweepRecording(dir_.string());
    ASSERT_FALSE(r.ok()) << index;
    EXPECT_NE(r.status().message().find(what), std::string::npos) << r.status().message();
  };
  const std::string head = "v2v-sweeps 1\nperiod_ns 100000000\nfootprint 4.5 1.9\nschedule_from 0\n";
  EXPECT_FALSE(ReadSweepRecording((dir_ / "none").string()).ok());
  expect_error("v2v-sweeps 2\n", "not a v2v sweep recording");
  expect_error("hello\n", "not a v2v sweep recording");
  expect_error("", "empty");
  expect_error("v2v-sweeps 1\nperiod_ns -5\n", "period_ns");
  expect_error("v2v-sweeps 1\nperiod_ns 100\nfootprint 0 2\n", "footprint");
  expect_error(head + "colour blue\n", "unknown key");
  expect_error(head + "sweep 0 0 1 2\n", "expected 'sweep");
  expect_error(head + "sweep 0 0 nan 2 0 a.pcd\n", "sweeps.txt:5:");  // refused as not finite or as unparsable
  expect_error(head + "sweep 0 0 1 2 0 ../../etc/passwd\n", "lie in the recording");
  expect_error(head + "sweep 0 0 1 2 0 missing.pcd\n", "missing.pcd");
  expect_error(head, "no sweep at or after schedule_from");
  std::ofstream(dir_ / "garbage.pcd") << "this is not a PCD file\n";
  expect_error(head + "sweep 0 0 1 2 0 garbage.pcd\n", "garbage.pcd");
  // Out of order: a valid recording's lines swapped.
  const sim::Scene scene = sim::GenerateScene(sim::SimConfig(), 300000);
  auto recorded = RecordSimSweeps(scene, scene.recording_actor, 1, 1, 1, 1);
  ASSERT_TRUE(recorded.ok());
  fs::remove_all(dir_);
  ASSERT_TRUE(WriteSweepRecording(dir_.string(), *recorded).ok());
  std::ifstream in(dir_ / "sweeps.txt");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t a = text.find("sweep 0"), b = text.find("sweep 1");
  ASSERT_NE(a, std::string::npos);
  ASSERT_NE(b, std::string::npos);
  const std::string swapped = text.substr(0, a) + text.substr(b) + text.substr(a, b - a);
  expect_error(swapped, "increasing frame and start order");
  EXPECT_FALSE(RecordSimSweeps(scene, scene.recording_actor, 1, 1, 2, 1).ok()) << "2 earlier sweeps do not fit before frame 1";
}

}  // namespace
}  // namespace v2v::vehicle
