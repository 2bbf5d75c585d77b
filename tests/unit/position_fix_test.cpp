#include "core/position_fix.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace pdr;

namespace {

PositionFix fix_at(double east, double north, double sigma) {
  PositionFix f;
  f.east_north_m = {east, north};
  f.sigma_m = sigma;
  return f;
}

}  // namespace

TEST(PositionFixTest, AFixFarSurerThanTheWalkMovesItToWithinAMetreOfTheFix) {
  // The walk 4 m uncertain, the fix 1 m, 5 m apart: within both, so weighed.
  const FixOutcome out = fuse_fix({0, 0}, 16.0, fix_at(3, 4, 1.0));
  EXPECT_FALSE(out.inconsistent);
  EXPECT_TRUE(out.taken);
  EXPECT_DOUBLE_EQ(out.distance_m, 5.0);
  EXPECT_LT((out.east_north_m - Eigen::Vector2d(3, 4)).norm(), 1.0);
  EXPECT_NEAR((out.east_north_m - Eigen::Vector2d(3, 4)).norm(), 5.0 / 17, 1e-12);  // 1 / (16 + 1) of the way left
  EXPECT_NEAR(out.variance_m2, 16.0 / 17, 1e-12);
}

TEST(PositionFixTest, AVagueFixBarelyMovesASureWalk) {
  const FixOutcome out = fuse_fix({10, 0}, 1.0, fix_at(0, 0, 10.0));
  EXPECT_FALSE(out.inconsistent);
  EXPECT_NEAR(out.east_north_m.x(), 10 - 10.0 / 101, 1e-12);
  EXPECT_LT(out.variance_m2, 1.0);
}

TEST(PositionFixTest, AFixBeyondBothUncertaintiesIsInconsistentAndTakenOrLeftAsSet) {
  // 10 m apart, each 1 m sure: 7 joint sigmas.
  const FixOutcome taken = fuse_fix({0, 0}, 1.0, fix_at(10, 0, 1.0));
  EXPECT_TRUE(taken.inconsistent);
  EXPECT_TRUE(taken.taken);
  EXPECT_EQ(taken.east_north_m, Eigen::Vector2d(10, 0));
  EXPECT_DOUBLE_EQ(taken.variance_m2, 1.0);

  FixSettings keep;
  keep.take_inconsistent = false;
  const FixOutcome left = fuse_fix({0, 0}, 1.0, fix_at(10, 0, 1.0), keep);
  EXPECT_TRUE(left.inconsistent);
  EXPECT_FALSE(left.taken);
  EXPECT_EQ(left.east_north_m, Eigen::Vector2d(0, 0));
  EXPECT_DOUBLE_EQ(left.variance_m2, 1.0);

  // Just inside the gate: weighed, not inconsistent.
  EXPECT_FALSE(fuse_fix({0, 0}, 1.0, fix_at(4.2, 0, 1.0)).inconsistent);
}

TEST(PositionFixTest, RefusesAFixThatIsNoPosition) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(fuse_fix({0, 0}, 1.0, fix_at(1, 1, 0.0)), std::invalid_argument);
  EXPECT_THROW(fuse_fix({0, 0}, 1.0, fix_at(1, 1, -1.0)), std::invalid_argument);
  EXPECT_THROW(fuse_fix({0, 0}, 1.0, fix_at(1, 1, nan)), std::invalid_argument);
  EXPECT_THROW(fuse_fix({0, 0}, 1.0, fix_at(nan, 1, 1.0)), std::invalid_argument);
  // A walk of no (or no usable) variance is taken as exact: a consistent fix moves it nowhere.
  EXPECT_EQ(fuse_fix({0, 0}, nan, fix_at(1, 0, 1.0)).east_north_m, Eigen::Vector2d(0, 0));
}
