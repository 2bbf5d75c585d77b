#include "core/error_stats.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace pdr;

TEST(ErrorStatsTest, PercentilesInterpolateBetweenRanks) {
  EXPECT_DOUBLE_EQ(percentile({4, 1, 3, 2}, 50), 2.5);
  EXPECT_DOUBLE_EQ(percentile({4, 1, 3, 2}, 0), 1);
  EXPECT_DOUBLE_EQ(percentile({4, 1, 3, 2}, 100), 4);
  EXPECT_DOUBLE_EQ(percentile({10}, 75), 10);
  EXPECT_TRUE(std::isnan(percentile({}, 50)));
}

TEST(ErrorStatsTest, UsesAbsoluteErrors) {
  const ErrorStats s = error_stats({-1, 2, -3, 4, 5});
  EXPECT_EQ(s.count, 5u);
  EXPECT_DOUBLE_EQ(s.mean, 3);
  EXPECT_DOUBLE_EQ(s.p50, 3);
  EXPECT_DOUBLE_EQ(s.p75, 4);
  EXPECT_DOUBLE_EQ(s.max, 5);
  EXPECT_EQ(error_stats({}).count, 0u);
}
