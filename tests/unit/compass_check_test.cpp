// Whether the compass turns with the gyroscope.
#include "core/compass_check.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace pdr {
namespace {

constexpr double kStride_s = 0.55;

TEST(CompassCheckTest, ACompassWhoseNorthStaysPutWhileTheWalkerTurnsIsTrusted) {
  CompassCheck c;
  for (int k = 0; k < 40; ++k) {
    // A loop every 35 s; north in the gyro-held frame stays at 0.3 rad but for a few degrees.
    c.add(k * kStride_s, 0.1 * k, 0.3 + 0.05 * std::sin(1.7 * k));
  }
  EXPECT_EQ(c.verdict(), CompassCheck::Verdict::Consistent);
  EXPECT_TRUE(c.trusted());
  EXPECT_LT(c.spread_rad(), 0.1);
}

TEST(CompassCheckTest, ACompassThatTurnsWithThePhoneIsNotTrusted) {
  CompassCheck c;
  // A raw field hundreds of microtesla off: its direction follows the phone.
  for (int k = 0; k < 40; ++k) c.add(k * kStride_s, 0.1 * k, 0.1 * k);
  EXPECT_EQ(c.verdict(), CompassCheck::Verdict::Inconsistent);
  EXPECT_FALSE(c.trusted());
  EXPECT_GT(c.spread_rad(), 0.4);
}

TEST(CompassCheckTest, AWalkStraightOnCannotBeJudgedAndKeepsTheVerdict) {
  CompassCheck c;
  for (int k = 0; k < 30; ++k) c.add(k * kStride_s, 0.01 * std::sin(k), 2.0 * k);
  EXPECT_EQ(c.verdict(), CompassCheck::Verdict::Unjudged);
  EXPECT_TRUE(c.trusted());  // believed until judged
  for (int k = 30; k < 60; ++k) c.add(k * kStride_s, 0.1 * (k - 30), 0.1 * (k - 30));
  ASSERT_EQ(c.verdict(), CompassCheck::Verdict::Inconsistent);
  // Then straight on again, the compass now steady: straight on judges nothing, the verdict stays.
  for (int k = 60; k < 100; ++k) c.add(k * kStride_s, 3.0, 1.0);
  EXPECT_EQ(c.verdict(), CompassCheck::Verdict::Inconsistent);
  c.reset();
  EXPECT_EQ(c.verdict(), CompassCheck::Verdict::Unjudged);
}

TEST(CompassCheckTest, OnlyTheLastSecondsAreJudged) {
  CompassCheck c;
  for (int k = 0; k < 40; ++k) c.add(k * kStride_s, 0.1 * k, 0.1 * k);  // wrong at first
  ASSERT_FALSE(c.trusted());
  // Calibrated now, and turning: within a window's length the old strides are gone.
  for (int k = 40; k < 80; ++k) c.add(k * kStride_s, 0.1 * k, -1.0);
  EXPECT_TRUE(c.trusted());
}

TEST(CompassCheckTest, HostileValuesAreIgnoredAndAClockGoingBackStartsAgain) {
  CompassCheck c;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int k = 0; k < 40; ++k) c.add(k * kStride_s, 0.1 * k, 0.1 * k);
  c.add(nan, 1, 1);
  c.add(30, nan, 1);
  c.add(30, 1, std::numeric_limits<double>::infinity());
  EXPECT_EQ(c.verdict(), CompassCheck::Verdict::Inconsistent);
  c.add(1.0, 0, 0);  // the clock went back: a fresh window, the verdict stays until judged
  EXPECT_EQ(c.verdict(), CompassCheck::Verdict::Inconsistent);
  CompassCheckSettings s;
  s.window_s = 0;
  EXPECT_THROW(CompassCheck{s}, std::invalid_argument);
}

}  // namespace
}  // namespace pdr
