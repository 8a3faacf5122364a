// VehicleNode on the in-process transport (Vendor::kInProcess): nodes in threads of one
// process exchange, link-model and fuse each other's frames with no DDS and no child
// processes — the node's logic under test at unit speed.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <thread>

#include "runtime/node/vehicle_node.h"
#include "core/crc32c.h"
#include "runtime/sim_clock.h"

namespace v2v::runtime {
namespace {

constexpr int64_t kPeriod = 50'000'000;

// `n` sweeps every kPeriod from t0 (sim ns), the vehicle driving along x at 10 m/s from x0.
RecordedSensorSource Sweeps(int n, double x0) {
  std::vector<SweepSlot> schedule;
  std::vector<SensorSweep> sweeps;
  for (int k = 0; k < n; ++k) {
    const int64_t t = 200'000'000 + k * kPeriod;
    schedule.push_back({k, t});
    sweeps.push_back({t, Se2(x0 + 10.0 * static_cast<double>(t) * 1e-9, 0, 0), {}});
  }
  return RecordedSensorSource(kPeriod, schedule, sweeps, RotatedBox{Eigen::Vector2d::Zero(), 4.5, 1.9, 0});
}

NodeOptions InProcess(uint32_t id, int domain, int64_t epoch, double loss = 0) {
  NodeOptions o;
  o.transport.in_process = {loss, 0, 7};
  o.id = id;
  o.fleet = {1, 2};
  o.vendor = Vendor::kInProcess;
  o.transport.domain_id = domain;
  o.epoch_unix_ns = epoch;
  o.link.policy = LinkPolicy::kIdeal;
  o.window = {150'000'000, 300'000'000};
  return o;
}

std::unique_ptr<SweepProcessor> Synthetic(uint32_t id) {
  auto p = std::make_unique<SyntheticProcessor>(800);
  p->set_sender(id);
  return p;
}

// Vehicles 1 and 2 on one bus (deliveries dropped with probability `loss`), run to the end in
// two threads: their summaries.
std::vector<StatusOr<NodeSummary>> RunTwoNodes(int domain, int sweeps, double loss = 0) {
  const int64_t epoch = SimClock::WallNowNs() + 100'000'000;
  RecordedSensorSource s1 = Sweeps(sweeps, 0), s2 = Sweeps(sweeps, 20);
  auto n1 = VehicleNode::Create(InProcess(1, domain, epoch, loss), s1, Synthetic(1));
  auto n2 = VehicleNode::Create(InProcess(2, domain, epoch, loss), s2, Synthetic(2));
  if (!n1.ok() || !n2.ok()) return {n1.ok() ? n2.status() : n1.status()};
  StatusOr<NodeSummary> r2 = InternalError("not run");
  std::thread t2([&] { r2 = (*n2)->Run(); });
  StatusOr<NodeSummary> r1 = (*n1)->Run();
  t2.join();
  return {std::move(r1), std::move(r2)};
}

TEST(VehicleNodeInProcessTest, TwoNodesFuseEachOthersFramesEverySweep) {
  const int sweeps = 12;
  for (const StatusOr<NodeSummary>& r : RunTwoNodes(200 + ::getpid() % 20, sweeps)) {
    ASSERT_TRUE(r.ok()) << r.status().message();
    const NodeSummary& s = *r;
    EXPECT_EQ(s.sweeps, sweeps);
    EXPECT_EQ(s.sent_frames, static_cast<uint64_t>(sweeps));
    EXPECT_EQ(s.received_samples, static_cast<uint64_t>(sweeps)) << "the other's frames; its own are told apart";
    EXPECT_EQ(s.rejects.Rejected(), 0u);
    // Each sweep fuses the other's frame of the same sweep start (ideal link: it arrives at
    // that sweep's end, inside the 150 ms window).
    EXPECT_EQ(s.fused_frames, static_cast<uint64_t>(sweeps)) << NodeSummaryToJson(s);
    for (double dt : s.delta_t_ms) EXPECT_EQ(dt, 0.0);
    EXPECT_TRUE(s.accounting.Balanced()) << NodeSummaryToJson(s);
    EXPECT_EQ(s.accounting.dds_lost, 0u);
  }
}

// Two nodes, and a third writer on the same bus speaking for vehicle 2 with plausible-looking
// frames: the next seq before vehicle 2 sends it (a pre-claim that would make the genuine frame
// a duplicate), seqs far ahead (pushing the window), and jumps across the map. Vehicle 2's
// writer was bound by its first frame, so every forgery is an identity_conflict, judged before
// anything it could spend: vehicle 1 fuses all of vehicle 2's frames, as in the run without it.
// kSpoofFirst: after the first sweep starts, before vehicle 2's first frame (sent at its end).
enum class Attack { kNone, kSpoofBound, kPreStart, kSpoofFirst };

// `registry`: a directory where the nodes name their writers (NodeOptions::writer_registry_dir).
StatusOr<NodeSummary> RunPair(int domain, Attack attack, int sweeps, uint64_t* forged, const std::string& registry = "") {
  const int64_t epoch = SimClock::WallNowNs() + 100'000'000;
  RecordedSensorSource s1 = Sweeps(sweeps, 0), s2 = Sweeps(sweeps, 20);
  NodeOptions o1 = InProcess(1, domain, epoch), o2 = InProcess(2, domain, epoch);
  o1.writer_registry_dir = o2.writer_registry_dir = registry;
  auto n1 = VehicleNode::Create(o1, s1, Synthetic(1));
  auto n2 = VehicleNode::Create(o2, s2, Synthetic(2));
  if (!n1.ok()) return n1.status();
  if (!n2.ok()) return n2.status();
  TransportOptions to;
  to.domain_id = domain;
  auto rogue = CreateTransport(Vendor::kInProcess, to);
  if (!rogue.ok()) return rogue.status();
  auto writer = (*rogue)->CreateWriter(TopicKind::kFeatureFrame, "v2v_features", SensorStreamQos());
  if (!writer.ok()) return writer.status();
  std::thread t2([&] { (void)(*n2)->Run(); });
  std::thread spoofer([&] {
    if (attack == Attack::kNone) return;
    const SimClock clock(epoch, 1.0);
    if (attack == Attack::kPreStart) {  // before anyone's first sweep: vehicle 2's first seq, plausible for a frame at 200 ms
      clock.SleepUntil(60'000'000);
      for (int i = 0; i < 10; ++i) {
        FeatureFrame f = std::get<FeatureFrame>(*SyntheticProcessor(800).Produce(0, 0));
        f.header.sender_id = 2;
        f.header.seq = static_cast<uint64_t>(i % 2);
        f.header.sweep_start_ns = 200'000'000;
        f.header.pose = {5000.0, 0, 0, 1, 0, 0, 0};
        f.crc32c = Crc32c(f.bitstream.data(), f.bitstream.size());
        if ((*writer)->Publish(f).ok()) ++*forged;
        clock.SleepUntil(clock.NowNs() + 10'000'000);
      }
      return;
    }
    if (attack == Attack::kSpoofFirst) {  // vehicle 2's sweep 0, plausible, before vehicle 2 sends it at 250 ms
      clock.SleepUntil(215'000'000);
      for (int i = 0; i < 3; ++i) {
        FeatureFrame f = std::get<FeatureFrame>(*SyntheticProcessor(800).Produce(0, 0));
        f.header.sender_id = 2;
        f.header.seq = static_cast<uint64_t>(i);
        f.header.sweep_start_ns = 200'000'000 - 50'000'000 * (2 - i);
        f.header.pose = {20.0 + 0.5 * (i - 2), 0, 0, 1, 0, 0, 0};
        f.crc32c = Crc32c(f.bitstream.data(), f.bitstream.size());
        if ((*writer)->Publish(f).ok()) ++*forged;
        clock.SleepUntil(clock.NowNs() + 5'000'000);
      }
      return;
    }
    clock.SleepUntil(320'000'000);  // after vehicle 2's first frame (sweep 0 ends at 250 ms)
    for (int i = 0; i < 40; ++i) {
      const int64_t now = clock.NowNs();
      const uint64_t next = static_cast<uint64_t>(std::max<int64_t>(0, (now - 200'000'000) / kPeriod + 1));
      FeatureFrame f = std::get<FeatureFrame>(*SyntheticProcessor(800).Produce(static_cast<int>(next), 0));
      f.header.sender_id = 2;
      f.header.seq = i % 2 ? next : next + 1000;
      f.header.sweep_start_ns = 200'000'000 + static_cast<int64_t>(next) * kPeriod;
      f.header.pose = {i % 3 ? 20.0 + 0.5 * static_cast<double>(next) : 5000.0, 0, 0, 1, 0, 0, 0};
      f.crc32c = Crc32c(f.bitstream.data(), f.bitstream.size());
      if ((*writer)->Publish(f).ok()) ++*forged;
      clock.SleepUntil(now + 10'000'000);
    }
  });
  StatusOr<NodeSummary> r1 = (*n1)->Run();
  spoofer.join();
  t2.join();
  return r1;
}

TEST(VehicleNodeInProcessTest, ASpooferOfABoundSenderIsAConflictAndCostsTheVictimNothing) {
  const int sweeps = 14;
  uint64_t none = 0, forged = 0;
  const auto clean = RunPair(230 + ::getpid() % 20, Attack::kNone, sweeps, &none);
  const auto attacked = RunPair(250 + ::getpid() % 20, Attack::kSpoofBound, sweeps, &forged);
  ASSERT_TRUE(clean.ok()) << clean.status().message();
  ASSERT_TRUE(attacked.ok()) << attacked.status().message();
  EXPECT_EQ(forged, 40u);
  EXPECT_EQ(clean->fused_frames, static_cast<uint64_t>(sweeps));
  EXPECT_EQ(attacked->fused_frames, clean->fused_frames) << NodeSummaryToJson(*attacked);
  EXPECT_EQ(attacked->delta_t_ms, clean->delta_t_ms);
  const auto& by = attacked->rejects.by_reason;
  EXPECT_EQ(by[static_cast<size_t>(RejectReason::kIdentityConflict)], forged) << NodeSummaryToJson(*attacked);
  EXPECT_EQ(attacked->rejects.Rejected(), forged) << "nothing genuine rejected";
  EXPECT_EQ(attacked->window.out_of_order, 0u);
  EXPECT_EQ(attacked->sender_rebinds, 0u);
  EXPECT_TRUE(attacked->accounting.Balanced()) << NodeSummaryToJson(*attacked);
}

// The same spoofer before the fleet's first sweep, claiming vehicle 2's first seq: had it been
// taken, it would have bound vehicle 2's id to the spoofer and seeded its plausibility far
// away. Nothing taken before the node's first sweep is accepted (before_start).
TEST(VehicleNodeInProcessTest, NothingBeforeTheFirstSweepIsAcceptedSoIdsCannotBeTakenEarly) {
  const int sweeps = 10;
  uint64_t forged = 0;
  const auto attacked = RunPair(270 + ::getpid() % 20, Attack::kPreStart, sweeps, &forged);
  ASSERT_TRUE(attacked.ok()) << attacked.status().message();
  EXPECT_EQ(forged, 10u);
  EXPECT_EQ(attacked->rejects.by_reason[static_cast<size_t>(RejectReason::kBeforeStart)], forged) << NodeSummaryToJson(*attacked);
  EXPECT_EQ(attacked->rejects.Rejected(), forged) << "nothing genuine rejected";
  EXPECT_EQ(attacked->fused_frames, static_cast<uint64_t>(sweeps)) << NodeSummaryToJson(*attacked);
}

// A spoofer speaking for vehicle 2 before vehicle 2 does: on a plain bus the first writer wins
// the id and the genuine frames are the conflicts — unless the nodes named their writers in a
// shared registry (writer_registry.h), which pins vehicle 2's id to vehicle 2's writers.
TEST(VehicleNodeInProcessTest, ASpooferThatSpeaksFirstWinsTheIdUnlessTheFleetNamedItsWriters) {
  const int sweeps = 12;
  uint64_t forged_open = 0, forged_pinned = 0;
  const std::string dir = ::testing::TempDir() + "/writers_" + std::to_string(::getpid());
  const auto open = RunPair(310 + ::getpid() % 20, Attack::kSpoofFirst, sweeps, &forged_open);
  const auto pinned = RunPair(330 + ::getpid() % 20, Attack::kSpoofFirst, sweeps, &forged_pinned, dir);
  ASSERT_TRUE(open.ok()) << open.status().message();
  ASSERT_TRUE(pinned.ok()) << pinned.status().message();
  EXPECT_EQ(forged_open, 3u);
  EXPECT_EQ(forged_pinned, 3u);
  EXPECT_LT(open->fused_frames, static_cast<uint64_t>(sweeps) / 2) << "first come: " << NodeSummaryToJson(*open);
  EXPECT_GT(open->rejects.by_reason[static_cast<size_t>(RejectReason::kIdentityConflict)], 5u) << "vehicle 2's own frames";
  std::printf("vehicle 1 fused %llu of %d of vehicle 2's frames first-come, %llu pinned\n",
              static_cast<unsigned long long>(open->fused_frames), sweeps, static_cast<unsigned long long>(pinned->fused_frames));
  EXPECT_EQ(pinned->pinned_senders, 1u);
  EXPECT_EQ(pinned->fused_frames, static_cast<uint64_t>(sweeps)) << NodeSummaryToJson(*pinned);
  EXPECT_EQ(pinned->rejects.by_reason[static_cast<size_t>(RejectReason::kIdentityConflict)], forged_pinned) << NodeSummaryToJson(*pinned);
  EXPECT_EQ(pinned->rejects.Rejected(), forged_pinned) << "nothing genuine rejected";
  std::filesystem::remove_all(dir);
}

// Samples DDS loses before the node takes them reach no reject counter; the senders' numbering
// shows them: with 30 % of deliveries dropped, what a node received plus what it counts unseen
// is every frame the other sent (but those lost before the first or after the last it got).
TEST(VehicleNodeInProcessTest, FramesLostBeforeTheNodeAreCountedUnseen) {
  const int sweeps = 16;
  const std::vector<StatusOr<NodeSummary>> runs = RunTwoNodes(290 + ::getpid() % 20, sweeps, 0.3);
  ASSERT_EQ(runs.size(), 2u) << runs[0].status().message();
  for (const StatusOr<NodeSummary>& r : runs) {
    ASSERT_TRUE(r.ok()) << r.status().message();
    const NodeSummary& s = *r;
    EXPECT_LT(s.received_samples, static_cast<uint64_t>(sweeps));
    EXPECT_GT(s.accounting.unseen, 0u) << NodeSummaryToJson(s);
    EXPECT_LE(s.received_samples + s.accounting.unseen, static_cast<uint64_t>(sweeps));
    EXPECT_GE(s.received_samples + s.accounting.unseen, static_cast<uint64_t>(sweeps) - 4) << NodeSummaryToJson(s);
    EXPECT_TRUE(s.accounting.Balanced());
  }
}

}  // namespace
}  // namespace v2v::runtime
