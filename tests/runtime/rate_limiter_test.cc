#include "runtime/node/rate_limiter.h"

#include <gtest/gtest.h>

namespace v2v::runtime {
namespace {

constexpr int64_t kMs = 1'000'000;

TEST(RateLimiterTest, ASenderAtTheSweepRateIsNeverLimited) {
  SenderRateLimiter l(20.0, 5.0);
  for (int k = 0; k < 1000; ++k) EXPECT_TRUE(l.Allow(7, k * 100 * kMs)) << k;
}

TEST(RateLimiterTest, AFloodIsCutToTheRateAfterTheBurst) {
  SenderRateLimiter l(20.0, 5.0);
  int allowed = 0;
  for (int k = 0; k < 1000; ++k) allowed += l.Allow(7, k * kMs);  // 1000 frames in 1 s
  EXPECT_GE(allowed, 5 + 19);
  EXPECT_LE(allowed, 5 + 21);
}

TEST(RateLimiterTest, SendersHaveTheirOwnBuckets) {
  SenderRateLimiter l(20.0, 2.0);
  EXPECT_TRUE(l.Allow(1, 0));
  EXPECT_TRUE(l.Allow(1, 0));
  EXPECT_FALSE(l.Allow(1, 0));
  EXPECT_TRUE(l.Allow(2, 0)) << "another sender is not affected";
  EXPECT_TRUE(l.Allow(1, 50 * kMs)) << "one token back after 1/20 s";
}

TEST(RateLimiterTest, TimeGoingBackwardsGivesNoTokens) {
  SenderRateLimiter l(20.0, 1.0);
  EXPECT_TRUE(l.Allow(1, 1000 * kMs));
  EXPECT_FALSE(l.Allow(1, 0));
  EXPECT_FALSE(l.Allow(1, 1000 * kMs));
}

}  // namespace
}  // namespace v2v::runtime
