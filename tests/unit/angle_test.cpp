#include "core/angle.hpp"

#include <gtest/gtest.h>

#include <numbers>
#include <vector>

using namespace pdr;

namespace {
constexpr double kPi = std::numbers::pi;
}

TEST(AngleTest, WrapsRadiansIntoMinusPiToPi) {
  EXPECT_DOUBLE_EQ(wrap_angle(3 * kPi), kPi);
  EXPECT_DOUBLE_EQ(wrap_angle(-kPi), kPi) << "the half-open end: -pi is pi";
  EXPECT_NEAR(wrap_angle(2 * kPi + 0.25), 0.25, 1e-15);
  EXPECT_NEAR(wrap_angle(-2 * kPi - 0.25), -0.25, 1e-15);
}

TEST(AngleTest, WrapsDegreesIntoACompassHeading) {
  EXPECT_EQ(wrap_degrees(-10), 350);
  EXPECT_EQ(wrap_degrees(720), 0);
  EXPECT_EQ(wrap_degrees(359.5), 359.5);
  EXPECT_EQ(wrap_degrees(-360), 0);
}

TEST(AngleTest, ConvertsBetweenDegreesAndRadians) {
  EXPECT_EQ(deg_to_rad(180), kPi);
  EXPECT_EQ(rad_to_deg(kPi / 2), 90);
  EXPECT_NEAR(rad_to_deg(deg_to_rad(33.3)), 33.3, 1e-13);
}

TEST(AngleTest, TheCircularMeanOfAnglesEitherSideOfNorthIsNorth) {
  CircularMean m;
  m.add(deg_to_rad(350));
  m.add(deg_to_rad(10));
  EXPECT_NEAR(m.value(), 0, 1e-12) << "the arithmetic mean would be 180 degrees";

  CircularMean south;
  south.add(deg_to_rad(170));
  south.add(deg_to_rad(-170));
  EXPECT_NEAR(std::abs(south.value()), kPi, 1e-12);

  CircularMean weighted;
  for (double deg : {0.0, 0.0, 90.0}) weighted.add(deg_to_rad(deg));
  EXPECT_NEAR(weighted.value(), std::atan2(1.0, 2.0), 1e-12);

  EXPECT_EQ(CircularMean{}.value(), 0) << "nothing added";
}

TEST(AngleTest, TheCircularMedianIgnoresAFewReversedSamples) {
  const std::vector<double> angles{deg_to_rad(-175), deg_to_rad(178), deg_to_rad(179), deg_to_rad(2), deg_to_rad(-176)};
  EXPECT_DOUBLE_EQ(circular_median(angles), deg_to_rad(179)) << "the middle of 178..185 degrees, across the wrap";
  CircularMean mean;
  for (double a : angles) mean.add(a);
  EXPECT_GT(std::abs(wrap_angle(mean.value() - deg_to_rad(179))), deg_to_rad(2)) << "the mean is pulled by the 2";
  EXPECT_EQ(circular_median({}), 0);
}
