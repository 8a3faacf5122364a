#include "runtime/link/link_model.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <random>

namespace v2v::runtime {
namespace {

constexpr int64_t kMs = 1'000'000;

LinkOptions ExactRadio() {
  LinkOptions o;
  o.policy = LinkPolicy::kRadio;
  o.jitter_sigma_s = 0.0;
  o.per_at_range = 0.0;
  return o;
}

Transmission Tx(uint32_t sender, uint64_t seq, int64_t ready_ns, size_t bytes, double x) {
  return {sender, seq, ready_ns, bytes, Eigen::Vector2d(x, 0.0)};
}

std::unique_ptr<LinkModel> Make(const LinkOptions& o, uint32_t receiver = 0) {
  auto m = CreateLinkModel(o, receiver);
  EXPECT_TRUE(m.ok()) << m.status();
  return std::move(*m);
}

TEST(LinkModelTest, IdealDeliversEverythingAtReadyTime) {
  LinkOptions o;
  o.policy = LinkPolicy::kIdeal;
  auto dut = Make(o);
  dut->Submit(Tx(1, 0, 10 * kMs, 1'000'000, 500.0));
  dut->Submit(Tx(2, 0, 5 * kMs, 10, 0.0));
  EXPECT_TRUE(dut->Advance(4 * kMs).empty());
  const auto out = dut->Advance(20 * kMs);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].sender, 2u);  // ready order
  EXPECT_TRUE(out[1].delivered);
  EXPECT_EQ(out[1].arrival_ns, 10 * kMs);
}

TEST(LinkModelTest, ArrivalIsAirtimeAtTheTableRatePlusLatency) {
  auto dut = Make(ExactRadio());
  dut->Submit(Tx(1, 0, 100 * kMs, 30'000, 10.0));
  const auto out = dut->Advance(200 * kMs);
  ASSERT_EQ(out.size(), 1u);
  ASSERT_TRUE(out[0].delivered);
  const double rate = 27.0 - 2.0 * 10.0 / 120.0;  // Mbps, interpolated
  EXPECT_NEAR(out[0].rate_mbps, rate, 1e-9);
  const double expected = 0.100 + 30'000 * 8 / (rate * 1e6) + 0.002;
  EXPECT_NEAR(out[0].arrival_ns * 1e-9, expected, 1e-8);
  EXPECT_NEAR(RateAtDistance(ExactRadio(), 120.0), 0.0, 1e-12) << "beyond the 70 m broadcast range";
  LinkOptions wide = ExactRadio();
  wide.range_m = 300;
  EXPECT_NEAR(RateAtDistance(wide, 120.0), 25.0, 1e-12);
  EXPECT_NEAR(RateAtDistance(wide, 160.0), 18.5, 1e-12);
}

TEST(LinkModelTest, RangeCutOff) {
  auto dut = Make(ExactRadio());
  dut->Submit(Tx(1, 0, 0, 1000, 69.0));
  dut->Submit(Tx(2, 0, 0, 1000, 71.0));
  dut->Submit(Tx(3, 0, 0, 1000, 500.0));
  const auto out = dut->Advance(kMs * 100);
  ASSERT_EQ(out.size(), 3u);
  for (const auto& r : out) {
    if (r.sender == 1) {
      EXPECT_TRUE(r.delivered);
    }
    if (r.sender != 1) {
      EXPECT_EQ(r.drop, LinkDrop::kOutOfRange);
    }
  }
}

TEST(LinkModelTest, SendersContendForOneChannel) {
  auto dut = Make(ExactRadio());
  dut->Submit(Tx(1, 0, 0, 25'000, 0.0));  // 27 Mbps at 0 m: 7.407 ms
  dut->Submit(Tx(2, 0, 0, 25'000, 0.0));
  dut->Submit(Tx(3, 0, 20 * kMs, 25'000, 0.0));  // channel idle again by then
  const auto out = dut->Advance(100 * kMs);
  ASSERT_EQ(out.size(), 3u);
  const double air = 25'000 * 8 / 27e6;
  EXPECT_NEAR(out[0].tx_start_ns * 1e-9, 0.0, 1e-9);
  EXPECT_NEAR(out[1].tx_start_ns * 1e-9, air, 1e-8) << "second waits for the first";
  EXPECT_NEAR(out[2].tx_start_ns * 1e-9, 0.020, 1e-9);
  EXPECT_NEAR(out[1].arrival_ns * 1e-9, 2 * air + 0.002, 1e-8);
}

TEST(LinkModelTest, FullSenderQueueDropsItsOldestWaitingFrame) {
  LinkOptions o = ExactRadio();
  o.queue_limit = 2;
  auto dut = Make(o);
  for (uint64_t s = 0; s < 5; ++s) dut->Submit(Tx(1, s, static_cast<int64_t>(s), 300'000, 0.0));  // 89 ms each
  const auto out = dut->Advance(2000 * kMs);
  std::vector<uint64_t> dropped, delivered;
  for (const auto& r : out) (r.drop == LinkDrop::kQueueOverflow ? dropped : delivered).push_back(r.seq);
  // seq 0 starts at once; 1, 2 wait; 3 evicts 1; 4 evicts 2.
  EXPECT_EQ(dropped, (std::vector<uint64_t>{1, 2}));
  std::sort(delivered.begin(), delivered.end());
  EXPECT_EQ(delivered, (std::vector<uint64_t>{0, 3, 4}));
}

TEST(LinkModelTest, LossRateMatchesThePerFragmentErrorRate) {
  LinkOptions o = ExactRadio();
  o.per_at_range = 0.01;
  auto dut = Make(o);
  const int n = 4000;
  for (int i = 0; i < n; ++i) dut->Submit(Tx(1, static_cast<uint64_t>(i), i * 100 * kMs, 30'800, 70.0));  // 22 fragments
  int lost = 0;
  for (const auto& r : dut->Advance(static_cast<int64_t>(n + 1) * 100 * kMs)) lost += r.drop == LinkDrop::kLost;
  const double expected = 1.0 - std::pow(0.99, 22);
  EXPECT_NEAR(static_cast<double>(lost) / n, expected, 0.025);
  EXPECT_NEAR(FragmentErrorRate(o, 35.0), 0.0025, 1e-12);
}

TEST(LinkModelTest, OutcomesDependOnSeedNotOnSubmissionOrder) {
  LinkOptions o = ExactRadio();
  o.per_at_range = 0.02;
  o.jitter_sigma_s = 0.001;
  std::vector<Transmission> txs;
  for (uint32_t s = 1; s <= 4; ++s)
    for (uint64_t q = 0; q < 50; ++q) txs.push_back(Tx(s, q, static_cast<int64_t>(q) * 100 * kMs + s * kMs, 20'000, 60.0));
  auto run = [&](const LinkOptions& opt, bool shuffle) {
    auto dut = Make(opt, 9);
    std::vector<Transmission> t = txs;
    if (shuffle) std::shuffle(t.begin(), t.end(), std::mt19937(3));
    for (const auto& x : t) dut->Submit(x);
    std::vector<std::tuple<uint32_t, uint64_t, bool, int64_t>> r;
    for (const auto& x : dut->Advance(100'000 * kMs)) r.emplace_back(x.sender, x.seq, x.delivered, x.arrival_ns);
    return r;
  };
  EXPECT_EQ(run(o, false), run(o, true));
  LinkOptions other = o;
  other.seed = 2;
  EXPECT_NE(run(o, false), run(other, false));
}

TEST(LinkModelTest, GilbertElliottLossComesInBursts) {
  LinkOptions o = ExactRadio();
  o.gilbert_elliott = true;
  o.per_at_range = 0.0;
  o.ge_p_good_to_bad = 0.002;
  o.ge_p_bad_to_good = 0.05;
  o.ge_loss_bad = 0.2;
  auto dut = Make(o);
  const int n = 6000;
  for (int i = 0; i < n; ++i) dut->Submit(Tx(1, static_cast<uint64_t>(i), i * 100 * kMs, 2'800, 10.0));  // 2 fragments
  std::vector<bool> lost;
  for (const auto& r : dut->Advance(static_cast<int64_t>(n + 1) * 100 * kMs)) lost.push_back(r.drop == LinkDrop::kLost);
  int losses = 0, after_loss = 0, loss_after_loss = 0;
  for (size_t i = 0; i < lost.size(); ++i) {
    losses += lost[i];
    if (i > 0 && lost[i - 1]) ++after_loss, loss_after_loss += lost[i];
  }
  ASSERT_GT(losses, 20);
  const double p = static_cast<double>(losses) / n;
  const double p_cond = static_cast<double>(loss_after_loss) / after_loss;
  EXPECT_GT(p_cond, 2.0 * p) << "a loss makes the next loss more likely";
}

TEST(LinkModelTest, SettleHoldsBackRecentFrames) {
  LinkOptions o = ExactRadio();
  o.settle_s = 0.05;
  auto dut = Make(o);
  dut->Submit(Tx(1, 0, 100 * kMs, 100, 0.0));
  EXPECT_TRUE(dut->Advance(120 * kMs).empty());
  EXPECT_EQ(dut->Advance(160 * kMs).size(), 1u);
}

TEST(LinkModelTest, TracePolicyReplaysDelayAndLoss) {
  const std::string path = ::testing::TempDir() + "trace_" + std::to_string(::getpid()) + ".txt";
  {
    std::ofstream f(path);
    f << "# sender receiver seq delay_s lost\n1 * 0 0.010 0\n1 5 1 0.020 0\n1 6 1 0.5 0\n2 * 0 0 1\n";
  }
  LinkOptions o;
  o.policy = LinkPolicy::kTrace;
  o.trace_file = path;
  auto dut = Make(o, 5);
  dut->Submit(Tx(1, 0, 0, 10, 0));
  dut->Submit(Tx(1, 1, 100 * kMs, 10, 0));
  dut->Submit(Tx(2, 0, 0, 10, 0));
  dut->Submit(Tx(3, 0, 0, 10, 0));  // not in the trace: lost
  const auto out = dut->Advance(kMs * 1000);
  ASSERT_EQ(out.size(), 4u);
  int delivered = 0;
  for (const auto& r : out) {
    if (r.sender == 1 && r.seq == 0) {
      EXPECT_EQ(r.arrival_ns, 10 * kMs);
    }
    if (r.sender == 1 && r.seq == 1) {
      EXPECT_EQ(r.arrival_ns, 120 * kMs);
    }
    delivered += r.delivered;
  }
  EXPECT_EQ(delivered, 2);
  { std::ofstream f(path); f << "1 * zero 0.1 0\n"; }
  EXPECT_EQ(CreateLinkModel(o, 5).status().code(), StatusCode::kDataLoss);
  std::remove(path.c_str());
  o.trace_file = "/nonexistent/trace";
  EXPECT_EQ(CreateLinkModel(o, 5).status().code(), StatusCode::kNotFound);
}

TEST(LinkModelTest, BadOptionsAreRejected) {
  LinkOptions o;
  o.rate_table = {{0, 27}, {0, 20}};
  EXPECT_EQ(CreateLinkModel(o, 0).status().code(), StatusCode::kInvalidArgument);
  o = LinkOptions();
  o.per_at_range = 1.5;
  EXPECT_FALSE(CreateLinkModel(o, 0).ok());
  EXPECT_EQ(ParseLinkPolicy("netem").status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace v2v::runtime
