#include "core/sim_time.h"

#include <gtest/gtest.h>

namespace v2v {
namespace {

TEST(SimTimeTest, NanosecondArithmeticIsExact) {
  const SimTime t = SimTime::FromSeconds(1.5);
  EXPECT_EQ(t.ns(), 1'500'000'000);
  const SimTime u = t + SimDuration::Milliseconds(250);
  EXPECT_EQ(u.ns(), 1'750'000'000);
  EXPECT_EQ((u - t).ns(), 250'000'000);
  EXPECT_DOUBLE_EQ((u - t).seconds(), 0.25);
  EXPECT_LT(t, u);
  EXPECT_EQ(SimDuration::Seconds(0.1).ns(), 100'000'000);
  EXPECT_EQ((SimDuration::Milliseconds(500) * 6).seconds(), 3.0);
}

TEST(SimTimeTest, NegativeTimesBeforeTheSnippet) {
  const SimTime t = SimTime::FromSeconds(-1.0);
  EXPECT_EQ(t.ns(), -1'000'000'000);
  EXPECT_EQ((SimTime() - t).ns(), 1'000'000'000);
}

}  // namespace
}  // namespace v2v
