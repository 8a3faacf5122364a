#include "core/stats.h"

#include <gtest/gtest.h>

namespace v2v {
namespace {

TEST(StatsTest, QuantilesInterpolateBetweenOrderStatistics) {
  EXPECT_DOUBLE_EQ(Quantile({}, 0.5), 0.0);
  EXPECT_DOUBLE_EQ(Quantile({7}, 0.9), 7.0);
  EXPECT_DOUBLE_EQ(Median({3, 1, 2}), 2.0);
  EXPECT_DOUBLE_EQ(Median({4, 1, 3, 2}), 2.5);
  EXPECT_DOUBLE_EQ(Quantile({10, 0, 20, 30, 40}, 0.0), 0.0);
  EXPECT_DOUBLE_EQ(Quantile({10, 0, 20, 30, 40}, 1.0), 40.0);
  EXPECT_DOUBLE_EQ(Quantile({10, 0, 20, 30, 40}, 0.95), 38.0);  // 0.95 * 4 = 3.8 -> 30 + 0.8 * 10
  EXPECT_DOUBLE_EQ(Quantile({1, 2}, 2.0), 2.0);                 // clamped
}

}  // namespace
}  // namespace v2v
