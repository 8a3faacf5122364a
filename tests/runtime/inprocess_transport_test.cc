// Vendor::kInProcess: the Transport contract without DDS — delivery in write order to the
// readers of the same domain, topic and partition; KEEP_LAST histories whose overwrites count
// as lost; type conflicts refused; injectable loss (seeded, reproducible) and delay;
// WaitForData wakes on a write from another thread.
#include <gtest/gtest.h>

#include <thread>

#include "runtime/sim_clock.h"
#include "runtime/transport/transport.h"

namespace v2v::runtime {
namespace {

TransportOptions Domain(int d, InProcessFaults faults = {}) {
  TransportOptions o;
  o.domain_id = d;
  o.in_process = faults;
  return o;
}

FeatureFrame Frame(uint32_t sender, uint64_t seq) {
  FeatureFrame f;
  f.header.sender_id = sender;
  f.header.seq = seq;
  f.bitstream.assign(10, static_cast<uint8_t>(seq));
  return f;
}

QosProfile Depth(int depth, std::string partition = "") {
  QosProfile q = SensorStreamQos();
  q.history_depth = depth;
  q.partition = std::move(partition);
  return q;
}

std::vector<uint64_t> Seqs(Reader& r) {
  std::vector<Received> got;
  EXPECT_TRUE(r.Take(&got, 1000).ok());
  std::vector<uint64_t> s;
  for (const Received& x : got) s.push_back(std::get<FeatureFrame>(x.message).header.seq);
  return s;
}

TEST(InProcessTransportTest, DeliversInWriteOrderToMatchingReadersOnly) {
  auto a = CreateTransport(Vendor::kInProcess, Domain(101));
  auto b = CreateTransport(Vendor::kInProcess, Domain(101));
  auto other_domain = CreateTransport(Vendor::kInProcess, Domain(102));
  ASSERT_TRUE(a.ok() && b.ok() && other_domain.ok());
  EXPECT_EQ((*a)->vendor(), Vendor::kInProcess);
  auto w = (*a)->CreateWriter(TopicKind::kFeatureFrame, "f", Depth(4, "sdv_3"));
  auto r = (*b)->CreateReader(TopicKind::kFeatureFrame, "f", Depth(64, "sdv_*"));
  auto wrong_partition = (*b)->CreateReader(TopicKind::kFeatureFrame, "f", Depth(64, "sdv_4"));
  auto wrong_topic = (*b)->CreateReader(TopicKind::kFeatureFrame, "g", Depth(64));
  auto far = (*other_domain)->CreateReader(TopicKind::kFeatureFrame, "f", Depth(64, "sdv_*"));
  ASSERT_TRUE(w.ok() && r.ok() && wrong_partition.ok() && wrong_topic.ok() && far.ok());
  EXPECT_EQ((*w)->GetStatus().matched, 1);
  EXPECT_EQ((*r)->GetStatus().matched, 1);
  for (uint64_t k = 0; k < 5; ++k) ASSERT_TRUE((*w)->Publish(Frame(3, k)).ok());
  std::vector<Received> got;
  ASSERT_TRUE((*r)->Take(&got, 2).ok());
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].info.writer_partition, "sdv_3");
  EXPECT_NE(got[0].info.writer_id, 0u);
  EXPECT_GT(got[0].info.source_timestamp_ns, 0);
  EXPECT_EQ(Seqs(**r), (std::vector<uint64_t>{2, 3, 4}));
  EXPECT_TRUE(Seqs(**wrong_partition).empty());
  EXPECT_TRUE(Seqs(**wrong_topic).empty());
  EXPECT_TRUE(Seqs(**far).empty());
  // Another writer is another writer id; a message of another type is refused.
  auto w2 = (*b)->CreateWriter(TopicKind::kFeatureFrame, "f", Depth(4, "sdv_3"));
  ASSERT_TRUE(w2.ok());
  ASSERT_TRUE((*w2)->Publish(Frame(3, 9)).ok());
  got.clear();
  ASSERT_TRUE((*r)->Take(&got, 10).ok());
  ASSERT_EQ(got.size(), 1u);
  EXPECT_NE(got[0].info.writer_id, 1u);
  EXPECT_FALSE((*w)->Publish(DetectionFrame{}).ok());
  EXPECT_FALSE((*a)->CreateReader(TopicKind::kDetectionFrame, "f", Depth(1)).ok()) << "a topic has one type";
}

TEST(InProcessTransportTest, OverwrittenHistoryCountsAsLost) {
  auto t = CreateTransport(Vendor::kInProcess, Domain(103));
  ASSERT_TRUE(t.ok());
  auto w = (*t)->CreateWriter(TopicKind::kFeatureFrame, "f", Depth(4));
  auto r = (*t)->CreateReader(TopicKind::kFeatureFrame, "f", Depth(3));
  ASSERT_TRUE(w.ok() && r.ok());
  for (uint64_t k = 0; k < 10; ++k) ASSERT_TRUE((*w)->Publish(Frame(1, k)).ok());
  EXPECT_EQ(Seqs(**r), (std::vector<uint64_t>{7, 8, 9}));
  EXPECT_EQ((*r)->GetStatus().samples_lost, 7u);
}

TEST(InProcessTransportTest, LossIsSeededAndDelayHoldsSamplesBack) {
  auto lossy = [](uint64_t seed) {
    auto t = CreateTransport(Vendor::kInProcess, Domain(104, {0.3, 0, seed}));
    auto w = (*t)->CreateWriter(TopicKind::kFeatureFrame, "f", Depth(4));
    auto r = (*t)->CreateReader(TopicKind::kFeatureFrame, "f", Depth(1000));
    for (uint64_t k = 0; k < 1000; ++k) EXPECT_TRUE((*w)->Publish(Frame(1, k)).ok());
    return Seqs(**r);
  };
  const auto a = lossy(7), b = lossy(7);
  EXPECT_EQ(a, b) << "the same seed drops the same samples";
  EXPECT_GT(a.size(), 600u);
  EXPECT_LT(a.size(), 800u);
  EXPECT_FALSE(CreateTransport(Vendor::kInProcess, Domain(104, {1.5, 0, 1})).ok());

  auto t = CreateTransport(Vendor::kInProcess, Domain(105, {0, 200'000'000, 1}));
  ASSERT_TRUE(t.ok());
  auto w = (*t)->CreateWriter(TopicKind::kFeatureFrame, "f", Depth(4));
  auto r = (*t)->CreateReader(TopicKind::kFeatureFrame, "f", Depth(8));
  ASSERT_TRUE(w.ok() && r.ok());
  const int64_t t0 = SimClock::WallNowNs();
  ASSERT_TRUE((*w)->Publish(Frame(1, 0)).ok());
  EXPECT_TRUE(Seqs(**r).empty()) << "not before its delay";
  EXPECT_TRUE((*r)->WaitForData(5'000'000'000));
  EXPECT_GE(SimClock::WallNowNs() - t0, 200'000'000);
  EXPECT_EQ(Seqs(**r), (std::vector<uint64_t>{0}));
}

TEST(InProcessTransportTest, WaitForDataWakesOnAWriteFromAnotherThread) {
  auto t = CreateTransport(Vendor::kInProcess, Domain(106));
  ASSERT_TRUE(t.ok());
  auto w = (*t)->CreateWriter(TopicKind::kFeatureFrame, "f", Depth(4));
  auto r = (*t)->CreateReader(TopicKind::kFeatureFrame, "f", Depth(8));
  ASSERT_TRUE(w.ok() && r.ok());
  EXPECT_FALSE((*r)->WaitForData(10'000'000));
  std::thread writer([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    EXPECT_TRUE((*w)->Publish(Frame(2, 5)).ok());
  });
  EXPECT_TRUE((*r)->WaitForData(30'000'000'000));
  writer.join();
  EXPECT_EQ(Seqs(**r), (std::vector<uint64_t>{5}));
}

}  // namespace
}  // namespace v2v::runtime
