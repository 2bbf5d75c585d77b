#include "core/map_matcher.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>

using namespace pdr;

namespace {

// An L-shaped corridor 3 m wide: 40 m north from the origin, then 30 m east.
std::shared_ptr<const FloorPlan> l_corridor() {
  const Ring outline{{-1.5, -1.5}, {1.5, -1.5}, {1.5, 38.5}, {30, 38.5}, {30, 41.5}, {-1.5, 41.5}};
  return std::make_shared<const FloorPlan>(std::vector<Ring>{outline}, std::vector<std::vector<Ring>>{});
}

constexpr double kStride_m = 0.7;

}  // namespace

TEST(MapMatcherTest, HoldsADriftingHeadingInsideTheCorridorAndTurnsWithIt) {
  MapMatcher matcher(l_corridor());
  matcher.start_at({0, 0}, 0.5);
  // The walker goes north 40 m, then east 28 m; the reported heading drifts 0.5 degrees a
  // stride to the right and the strides are reported 10 % short.
  int k = 0;
  Eigen::Vector2d truth{0, 0};
  double worst_m = 0;
  for (; truth.y() < 40; ++k) {
    truth.y() += kStride_m;
    matcher.on_stride(0.9 * kStride_m, 0.5 * k);
    worst_m = std::max(worst_m, std::abs(matcher.estimate().xy.x()));
  }
  EXPECT_LT(worst_m, 1.5) << "left the corridor's width";
  for (; truth.x() < 28; ++k) {
    truth.x() += kStride_m;
    matcher.on_stride(0.9 * kStride_m, 90 + 0.5 * k);
  }
  const MatchedPosition end = matcher.estimate();
  // Dead reckoning alone ends about 20 m off, its heading 50 to 90 degrees wrong by then.
  EXPECT_LT((end.xy - truth).norm(), 4.0) << end.xy.transpose();
  EXPECT_TRUE(end.converged);
  EXPECT_EQ(matcher.recoveries(), 0u);
}

TEST(MapMatcherTest, TheSameSeedGivesTheSameTrack) {
  MapMatcher a(l_corridor()), b(l_corridor());
  a.start_at({0, 0}, 0.5);
  b.start_at({0, 0}, 0.5);
  for (int k = 0; k < 30; ++k) {
    a.on_stride(kStride_m, 3);
    b.on_stride(kStride_m, 3);
  }
  EXPECT_EQ(a.estimate().xy, b.estimate().xy);
}

// With no fix the particles cover the whole L. Walking 30 m north and then east, only those that
// started near the L's southern end can have done so without meeting a wall.
TEST(MapMatcherTest, FindsTheWalkerWithoutAFixFromTheWalksShape) {
  MapMatcher matcher(l_corridor());
  matcher.start_anywhere();
  ASSERT_TRUE(matcher.started());
  EXPECT_FALSE(matcher.estimate().converged);
  Eigen::Vector2d truth{0, 4};
  for (; truth.y() < 40; truth.y() += kStride_m) matcher.on_stride(kStride_m, 0);
  for (; truth.x() < 20; truth.x() += kStride_m) matcher.on_stride(kStride_m, 90);
  const MatchedPosition end = matcher.estimate();
  EXPECT_TRUE(end.converged) << end.spread_m;
  EXPECT_LT((end.xy - truth).norm(), 3.0) << end.xy.transpose();
}

// Walking on through the end of the corridor: no hypothesis survives, and the filter starts
// again around where they were rather than leaving the walker in the wall or losing them.
TEST(MapMatcherTest, StartsAgainNearbyWhenEveryParticleMeetsAWall) {
  MapMatcher matcher(l_corridor());
  matcher.start_at({20, 40}, 0.3);
  for (int k = 0; k < 30; ++k) matcher.on_stride(kStride_m, 90);  // 21 m east; the end is 10 m away
  EXPECT_LT(matcher.estimate().xy.x(), 30.0);
  EXPECT_GT(matcher.recoveries(), 0u);
  const MatchedPosition end = matcher.estimate();
  EXPECT_LT(end.xy.x(), 30.0);
  EXPECT_NEAR(end.xy.y(), 40.0, 1.5);
}

TEST(MapMatcherTest, IgnoresStridesItCannotUse) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  MapMatcher matcher(l_corridor());
  matcher.on_stride(kStride_m, 0);  // before a start
  EXPECT_FALSE(matcher.started());
  matcher.start_at({0, 10}, 0.3);
  const Eigen::Vector2d before = matcher.estimate().xy;
  matcher.on_stride(nan, 0);
  matcher.on_stride(kStride_m, nan);
  matcher.on_stride(-1, 0);
  matcher.on_stride(std::numeric_limits<double>::infinity(), 0);
  matcher.on_stride(1e300, 0);
  EXPECT_EQ(matcher.estimate().xy, before);
  matcher.start_at({nan, 0}, 1.0);
  EXPECT_FALSE(matcher.started());
}

TEST(MapMatcherTest, APlanWithNoCorridorCannotStartWithoutAFix) {
  MapMatcher matcher(std::make_shared<const FloorPlan>(std::vector<Ring>{}, std::vector<std::vector<Ring>>{}));
  matcher.start_anywhere();
  EXPECT_FALSE(matcher.started());
}

// A shop beside the corridor, drawn closed: a heading that leans into it is held outside, as the
// walls of a room are crossed only with the door probability.
TEST(MapMatcherTest, KeepsOutOfRoomsTheHeadingLeansInto) {
  const Ring outline{{-10, -2}, {4, -2}, {4, 40}, {-10, 40}};
  const Ring shop{{-10, -1}, {-2, -1}, {-2, 40}, {-10, 40}};
  MapMatcher matcher(
      std::make_shared<const FloorPlan>(std::vector<Ring>{outline}, std::vector<std::vector<Ring>>{{shop}}));
  matcher.start_at({0, 0}, 0.3);
  for (int k = 0; k < 50; ++k) matcher.on_stride(kStride_m, -8);  // 35 m north, reported 8 degrees west of it
  // Dead reckoning ends 4.9 m west, inside the shop.
  EXPECT_GT(matcher.estimate().xy.x(), -2.0);
}

// 20 m north with strides reported 20 % short: a surveyed fix of 1 m at the truth weighs the
// particles, and the estimate moves between the two, nearer the fix as the fix is the surer.
TEST(MapMatcherTest, AFixWeighsTheParticlesAndTheEstimateMovesTowardsIt) {
  MapMatcher matcher(l_corridor());
  matcher.start_at({0, 0}, 0.5);
  for (int k = 0; k < 29; ++k) matcher.on_stride(0.8 * kStride_m, 0);
  const Eigen::Vector2d truth{0, 29 * kStride_m};
  const MatchedPosition before = matcher.estimate();
  EXPECT_GT((before.xy - truth).norm(), 3.0);
  EXPECT_EQ(matcher.on_fix(truth, 1.0), FixVerdict::taken);
  const MatchedPosition after = matcher.estimate();
  EXPECT_LT((after.xy - truth).norm(), 0.5 * (before.xy - truth).norm()) << after.xy.transpose();
  EXPECT_LT(after.spread_m, before.spread_m);
}

// A fix 30 m from a walk that has kept to a metre disagrees with it: reported, and taken or left
// as the settings say.
TEST(MapMatcherTest, AFixFarOutsideEveryonesUncertaintyIsReportedAsInconsistent) {
  const Eigen::Vector2d far{25, 40};
  for (bool take : {true, false}) {
    MapMatcherSettings settings;
    settings.take_inconsistent_fixes = take;
    MapMatcher matcher(l_corridor(), settings);
    matcher.start_at({0, 0}, 0.5);
    for (int k = 0; k < 10; ++k) matcher.on_stride(kStride_m, 0);
    const Eigen::Vector2d before = matcher.estimate().xy;
    EXPECT_EQ(matcher.on_fix(far, 1.0), take ? FixVerdict::inconsistent_taken : FixVerdict::inconsistent_left);
    if (take) {
      EXPECT_LT((matcher.estimate().xy - far).norm(), 1.0);
    } else {
      EXPECT_EQ(matcher.estimate().xy, before);
    }
  }
  MapMatcher matcher(l_corridor());
  EXPECT_EQ(matcher.on_fix({0, std::numeric_limits<double>::quiet_NaN()}, 1.0), FixVerdict::inconsistent_left);
  EXPECT_EQ(matcher.on_fix({0, 5}, 1.0), FixVerdict::taken);  // starts the filter
  EXPECT_TRUE(matcher.started());
}
