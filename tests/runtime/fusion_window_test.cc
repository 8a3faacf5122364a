#include "runtime/window/fusion_window.h"

#include <gtest/gtest.h>

#include <string>

namespace v2v::runtime {
namespace {

constexpr int64_t kMs = 1'000'000;

WindowEntry<std::string> E(uint32_t sender, uint64_t seq, int64_t start_ms, int64_t arrival_ms) {
  return {sender, seq, start_ms * kMs, arrival_ms * kMs, 0, "s" + std::to_string(sender) + "#" + std::to_string(seq)};
}

TEST(FusionWindowTest, FusesTheNewestEligibleFramePerSenderWithDeltaT) {
  FusionWindow<std::string> dut;  // window 100 ms, max age 200 ms
  EXPECT_EQ(dut.Insert(E(1, 0, 900, 930), 1000 * kMs), WindowVerdict::kAccepted);
  EXPECT_EQ(dut.Insert(E(1, 1, 950, 980), 1000 * kMs), WindowVerdict::kAccepted);
  EXPECT_EQ(dut.Insert(E(1, 2, 1020, 1060), 1000 * kMs), WindowVerdict::kAccepted);  // for a later sweep
  EXPECT_EQ(dut.Insert(E(2, 7, 990, 1090), 1000 * kMs), WindowVerdict::kAccepted);
  const auto got = dut.Collect(1000 * kMs);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].payload, "s1#1");
  EXPECT_EQ(got[0].delta_t_ns, 50 * kMs);
  EXPECT_EQ(got[1].payload, "s2#7");
  EXPECT_EQ(got[1].delta_t_ns, 10 * kMs);
  EXPECT_EQ(dut.counters().replaced, 1u) << "s1#0 was passed over";
  const auto next = dut.Collect(1100 * kMs);
  ASSERT_EQ(next.size(), 1u);
  EXPECT_EQ(next[0].payload, "s1#2");
  EXPECT_EQ(next[0].delta_t_ns, 80 * kMs);
  EXPECT_TRUE(dut.Collect(1200 * kMs).empty()) << "frames are consumed";
}

TEST(FusionWindowTest, DuplicatesOutOfOrderAndStaleAreCountedAndDropped) {
  FusionWindow<std::string> dut;
  EXPECT_EQ(dut.Insert(E(1, 5, 1000, 1010), 1000 * kMs), WindowVerdict::kAccepted);
  EXPECT_EQ(dut.Insert(E(1, 5, 1000, 1011), 1000 * kMs), WindowVerdict::kDuplicate);
  EXPECT_EQ(dut.Insert(E(1, 4, 900, 1012), 1000 * kMs), WindowVerdict::kOutOfOrder);
  EXPECT_EQ(dut.Insert(E(2, 0, 700, 1013), 1000 * kMs), WindowVerdict::kStale);
  EXPECT_EQ(dut.counters().duplicate, 1u);
  EXPECT_EQ(dut.counters().out_of_order, 1u);
  EXPECT_EQ(dut.counters().stale, 1u);
  EXPECT_EQ(dut.Collect(1000 * kMs).size(), 1u);
}

TEST(FusionWindowTest, LateFrameIsCountedOnceAndFusedNextSweepIfYoungEnough) {
  FusionWindow<std::string> dut;
  ASSERT_EQ(dut.Insert(E(3, 0, 1000, 1150), 1000 * kMs), WindowVerdict::kAccepted);  // deadline 1100
  EXPECT_TRUE(dut.Collect(1000 * kMs).empty());
  EXPECT_TRUE(dut.Collect(1000 * kMs).empty());
  EXPECT_EQ(dut.counters().late, 1u);
  const auto next = dut.Collect(1100 * kMs);
  ASSERT_EQ(next.size(), 1u);
  EXPECT_EQ(next[0].delta_t_ns, 100 * kMs);
}

TEST(FusionWindowTest, FramesAgeOutAndFutureFramesWait) {
  FusionWindow<std::string> dut;
  ASSERT_EQ(dut.Insert(E(4, 0, 1000, 1500), 1000 * kMs), WindowVerdict::kAccepted);
  EXPECT_TRUE(dut.Collect(1300 * kMs).empty());
  EXPECT_EQ(dut.counters().stale, 1u) << "never arrived in time, then too old";
  ASSERT_EQ(dut.Insert(E(5, 0, 1600, 1610), 1300 * kMs), WindowVerdict::kAccepted);
  EXPECT_TRUE(dut.Collect(1550 * kMs).empty()) << "starts after this sweep";
  EXPECT_EQ(dut.Collect(1600 * kMs).size(), 1u);
}

}  // namespace
}  // namespace v2v::runtime
