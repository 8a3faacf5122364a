#include "runtime/node/plausibility.h"

#include <gtest/gtest.h>

namespace v2v::runtime {
namespace {

FrameHeader At(uint32_t sender, uint64_t seq, double t_s, double x) {
  FrameHeader h;
  h.sender_id = sender;
  h.seq = seq;
  h.sweep_start_ns = static_cast<int64_t>(t_s * 1e9);
  h.pose.x = x;
  return h;
}

TEST(PlausibilityTest, AVehicleDrivingAt20MetresPerSecondIsPlausible) {
  SenderPlausibility p;
  for (uint64_t k = 0; k < 100; ++k) EXPECT_EQ(p.Check(At(3, k, 0.1 * k, 2.0 * k)), Plausibility::kOk) << k;
}

TEST(PlausibilityTest, ANewerFrameMustStartLater) {
  SenderPlausibility p;
  EXPECT_EQ(p.Check(At(3, 5, 1.0, 0)), Plausibility::kOk);
  EXPECT_EQ(p.Check(At(3, 6, 1.0, 0)), Plausibility::kNonMonotonic);
  EXPECT_EQ(p.Check(At(3, 7, 0.9, 0)), Plausibility::kNonMonotonic);
  EXPECT_EQ(p.Check(At(3, 4, 0.9, 0)), Plausibility::kOk) << "older seq: the window's business (out of order)";
  EXPECT_EQ(p.Check(At(3, 6, 1.1, 0)), Plausibility::kOk);
}

TEST(PlausibilityTest, TeleportingIsImplausibleAndDoesNotMoveTheReference) {
  SenderPlausibility p(70.0, 5.0);
  EXPECT_EQ(p.Check(At(3, 0, 0.0, 0)), Plausibility::kOk);
  EXPECT_EQ(p.Check(At(3, 1, 0.1, 500)), Plausibility::kImplausibleMotion) << "5 km/s";
  EXPECT_EQ(p.Check(At(3, 2, 0.2, 3)), Plausibility::kOk) << "judged against the last accepted frame";
  EXPECT_EQ(p.Check(At(4, 0, 0.2, 500)), Plausibility::kOk) << "senders are independent";
}

TEST(PlausibilityTest, SweepStartsMoveOnByWholePeriodsAtLeastAsManyAsTheSeq) {
  SenderPlausibility p(70.0, 5.0, 100'000'000);
  EXPECT_EQ(p.Check(At(3, 10, 1.0, 0)), Plausibility::kOk);
  EXPECT_EQ(p.Check(At(3, 11, 1.1, 0)), Plausibility::kOk);
  EXPECT_EQ(p.Check(At(3, 12, 1.2 + 0.009, 0)), Plausibility::kOk) << "sensor jitter within a tenth of a period";
  EXPECT_EQ(p.Check(At(3, 13, 1.2 + 0.009 + 0.15, 0)), Plausibility::kOffPeriod) << "half a period";
  EXPECT_EQ(p.Check(At(3, 13, 1.2 + 0.009 + 0.100000001, 0)), Plausibility::kOk) << "one period";
  EXPECT_EQ(p.Check(At(3, 14, 1.309 + 0.3, 0)), Plausibility::kOk) << "the sensor skipped two sweeps";
  EXPECT_EQ(p.Check(At(3, 18, 1.609 + 0.2, 0)), Plausibility::kOffPeriod) << "four seqs in two periods";
  EXPECT_EQ(p.Check(At(3, 15, 1.609 + 1e-9, 0)), Plausibility::kOffPeriod) << "a copy stamped a nanosecond later";
  EXPECT_EQ(p.Check(At(3, 15, 1.709, 0)), Plausibility::kOk) << "judged against the last accepted frame";
  SenderPlausibility unchecked(70.0, 5.0, 0);
  EXPECT_EQ(unchecked.Check(At(3, 0, 1.0, 0)), Plausibility::kOk);
  EXPECT_EQ(unchecked.Check(At(3, 1, 1.037, 0)), Plausibility::kOk) << "no period: not checked";
}

}  // namespace
}  // namespace v2v::runtime
