// VehicleNode on the in-process transport (Vendor::kInProcess): nodes in threads of one
// process exchange, link-model and fuse each other's frames with no DDS and no child
// processes — the node's logic under test at unit speed.
#include <gtest/gtest.h>
#include <unistd.h>

#include <thread>

#include "runtime/node/vehicle_node.h"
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

NodeOptions InProcess(uint32_t id, int domain, int64_t epoch) {
  NodeOptions o;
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

TEST(VehicleNodeInProcessTest, TwoNodesFuseEachOthersFramesEverySweep) {
  const int sweeps = 12;
  const int domain = 200 + ::getpid() % 20;
  const int64_t epoch = SimClock::WallNowNs() + 100'000'000;
  RecordedSensorSource s1 = Sweeps(sweeps, 0), s2 = Sweeps(sweeps, 20);
  auto n1 = VehicleNode::Create(InProcess(1, domain, epoch), s1, Synthetic(1));
  auto n2 = VehicleNode::Create(InProcess(2, domain, epoch), s2, Synthetic(2));
  ASSERT_TRUE(n1.ok()) << n1.status().message();
  ASSERT_TRUE(n2.ok()) << n2.status().message();
  StatusOr<NodeSummary> r2 = InternalError("not run");
  std::thread t2([&] { r2 = (*n2)->Run(); });
  const StatusOr<NodeSummary> r1 = (*n1)->Run();
  t2.join();
  for (const StatusOr<NodeSummary>* r : {&r1, static_cast<const StatusOr<NodeSummary>*>(&r2)}) {
    ASSERT_TRUE(r->ok()) << r->status().message();
    const NodeSummary& s = **r;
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

}  // namespace
}  // namespace v2v::runtime
