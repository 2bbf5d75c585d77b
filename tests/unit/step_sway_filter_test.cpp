#include "core/step_sway_filter.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace pdr;

namespace {

constexpr double kStep_s = 0.55;

}  // namespace

TEST(StepSwayFilterTest, RemovesTheLeftRightAlternationOfConsecutiveSteps) {
  StepSwayFilter filter;
  // 90 degrees plus 6 degrees of sway, left and right on alternate steps.
  for (int k = 0; k < 10; ++k) {
    const double out = filter.filter(k * kStep_s, 90 + (k % 2 ? 6 : -6), 1);
    if (k >= 2) {
      EXPECT_NEAR(out, 90, 1e-9) << "step " << k;
    }
  }
}

TEST(StepSwayFilterTest, FollowsASteadyTurnWithoutLagAcrossNorth) {
  StepSwayFilter filter;
  // 10 degrees a step clockwise through north: 340, 350, 360, 10, ...
  for (int k = 0; k < 8; ++k) {
    const double in = std::fmod(340 + 10 * k, 360.0);
    const double out = filter.filter(k * kStep_s, in, 1);
    EXPECT_NEAR(std::remainder(out - in, 360.0), 0, 1e-9) << "step " << k;
  }
}

TEST(StepSwayFilterTest, PassesTheFirstStepsStridesAndPausesThrough) {
  StepSwayFilter filter;
  EXPECT_EQ(filter.filter(0 * kStep_s, 84, 1), 84);
  EXPECT_EQ(filter.filter(1 * kStep_s, 96, 1), 96);  // only two steps so far
  EXPECT_NE(filter.filter(2 * kStep_s, 84, 1), 84);
  // A stride of two steps spans a whole sway period: untouched, and the history starts again.
  EXPECT_EQ(filter.filter(3 * kStep_s, 96, 2), 96);
  EXPECT_EQ(filter.filter(4 * kStep_s, 84, 1), 84);
  EXPECT_EQ(filter.filter(5 * kStep_s, 96, 1), 96);
  // A pause longer than max_gap_s, then a clock that went back: each starts the history again.
  EXPECT_EQ(filter.filter(5 * kStep_s + 2.5, 84, 1), 84);
  EXPECT_EQ(filter.filter(6 * kStep_s + 2.5, 96, 1), 96);
  EXPECT_EQ(filter.filter(1.0, 84, 1), 84);
  EXPECT_EQ(filter.filter(1.0 + kStep_s, 96, 1), 96);
  // A NaN heading passes as it is and is not remembered.
  EXPECT_TRUE(std::isnan(filter.filter(1.0 + 2 * kStep_s, std::numeric_limits<double>::quiet_NaN(), 1)));
  EXPECT_EQ(filter.filter(1.0 + 3 * kStep_s, 84, 1), 84);
}

TEST(StepSwayFilterTest, ZeroGapTurnsItOff) {
  StepSwayFilter filter(StepSwayFilterSettings{.max_gap_s = 0});
  for (int k = 0; k < 5; ++k) EXPECT_EQ(filter.filter(k * kStep_s, 90 + (k % 2 ? 6 : -6), 1), 90 + (k % 2 ? 6 : -6));
}
