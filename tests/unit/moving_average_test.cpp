// Unit tests for core/moving_average.
#include "core/moving_average.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

using pdr::MovingAverage;

TEST(MovingAverageTest, AveragesTheLastNAndWhatItHasAtTheStart) {
  MovingAverage avg(3);
  EXPECT_DOUBLE_EQ(avg.update({3, 0, 0}).x(), 3);    // only one so far
  EXPECT_DOUBLE_EQ(avg.update({6, 0, 0}).x(), 4.5);  // two
  EXPECT_DOUBLE_EQ(avg.update({9, 0, 0}).x(), 6);
  EXPECT_DOUBLE_EQ(avg.update({12, 3, -3}).x(), 9);  // 6, 9, 12
  EXPECT_DOUBLE_EQ(avg.update({12, 3, -3}).y(), 2);
  avg.reset();
  EXPECT_DOUBLE_EQ(avg.update({1, 1, 1}).z(), 1);
}

TEST(MovingAverageTest, StaysExactOverALongRun) {
  // Large values come and go; a running sum alone would keep their rounding errors.
  MovingAverage avg(5);
  Eigen::Vector3d y;
  for (int i = 0; i < 200000; ++i) y = avg.update({i % 2 ? 1e9 : 1e-3, 0, 0});
  for (int i = 0; i < 5; ++i) y = avg.update({0.25, 0, 0});
  EXPECT_DOUBLE_EQ(y.x(), 0.25);
}

TEST(MovingAverageTest, RejectsImpossibleLengths) {
  EXPECT_THROW(MovingAverage(0), std::invalid_argument);
  EXPECT_THROW(MovingAverage(1001), std::invalid_argument);
}
