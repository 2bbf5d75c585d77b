#include "core/matched_walk.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

using namespace pdr;

namespace {

// A corridor 3 m wide running 60 m north from the origin.
std::shared_ptr<const FloorPlan> corridor() {
  const Ring outline{{-1.5, -1.5}, {1.5, -1.5}, {1.5, 58.5}, {-1.5, 58.5}};
  return std::make_shared<const FloorPlan>(std::vector<Ring>{outline}, std::vector<std::vector<Ring>>{});
}

// The pipeline's stride: `length_m` towards `heading_deg`, ending at `*at` (moved by it).
PositionEvent stride(Eigen::Vector2d* at, double length_m, double heading_deg) {
  const double a = heading_deg * M_PI / 180;
  *at += length_m * Eigen::Vector2d(std::sin(a), std::cos(a));
  PositionEvent e;
  e.east_m = at->x();
  e.north_m = at->y();
  e.length_m = length_m;
  e.heading_deg = heading_deg;
  e.steps = 1;
  e.position_sigma_m = 0.5;
  return e;
}

}  // namespace

TEST(MatchedWalkTest, WithoutAPlanPositionsPassUnmatched) {
  MatchedWalk walk;
  Eigen::Vector2d at{0, 0};
  PositionEvent e = stride(&at, 0.7, 10);
  const PositionEvent before = e;
  walk.match(e, true);
  EXPECT_EQ(e.east_m, before.east_m);
  EXPECT_FALSE(e.unmatched_en);
  EXPECT_FALSE(walk.estimate());
}

// A placed walk whose compass reads 8 degrees east of the corridor: dead reckoning leaves the
// corridor after about 10 m, the matched position stays in it, with the pipeline's beside it.
TEST(MatchedWalkTest, APlacedWalkIsHeldInTheCorridorWithTheRawPositionBeside) {
  MatchedWalk walk;
  walk.set_plan(corridor());
  Eigen::Vector2d raw{0, 0};
  PositionEvent e;
  for (int k = 0; k < 70; ++k) {
    e = stride(&raw, 0.7, 8);
    walk.match(e, true);
    ASSERT_TRUE(e.unmatched_en);
    EXPECT_EQ(*e.unmatched_en, raw);
    EXPECT_LT(std::abs(e.east_m), 1.5) << "stride " << k;
  }
  EXPECT_GT(raw.x(), 6.0) << "dead reckoning alone is out of the corridor";
  EXPECT_NEAR(e.north_m, 70 * 0.7, 3.0);
  EXPECT_EQ(e.position_sigma_m, walk.estimate()->spread_m);
}

// Up the stairs to a floor with another plan: the walker is where they were, not anywhere on
// it; a restart (a reset) forgets where.
TEST(MatchedWalkTest, AnotherFloorsPlanStartsWhereTheWalkerWas) {
  MatchedWalk walk;
  walk.set_plan(corridor());
  Eigen::Vector2d raw{0, 0};
  for (int k = 0; k < 30; ++k) {
    PositionEvent e = stride(&raw, 0.7, 0);
    walk.match(e, true);
  }
  const Eigen::Vector2d was = walk.estimate()->xy;
  walk.set_plan(corridor());  // the same corridor drawn again for the floor above
  ASSERT_TRUE(walk.estimate());
  EXPECT_LT((walk.estimate()->xy - was).norm(), 1.0);
  // An idle walker's particles are freed; the next stride starts them where they were.
  walk.park();
  EXPECT_FALSE(walk.estimate());
  PositionEvent e = stride(&raw, 0.7, 0);
  walk.match(e, false);
  ASSERT_TRUE(walk.estimate());
  EXPECT_LT((walk.estimate()->xy - was).norm(), 2.0) << "not spread over the floor again";
  walk.restart();
  EXPECT_FALSE(walk.estimate());
}

// A fix (a position of 0 steps) starts or weighs the particles at its place; a resume (after a
// restart of pdrd) starts them where the walk was.
TEST(MatchedWalkTest, FixesAndResumesPlaceTheParticles) {
  MatchedWalk walk;
  walk.set_plan(corridor());
  PositionEvent fix;
  fix.east_m = 0;
  fix.north_m = 20;
  fix.position_sigma_m = 1;
  fix.steps = 0;
  walk.match(fix, true);
  ASSERT_TRUE(walk.estimate());
  EXPECT_NEAR(walk.estimate()->xy.y(), 20.0, 1.0);
  EXPECT_EQ(fix.unmatched_en, Eigen::Vector2d(0, 20));
  walk.resume_at({0, 40}, 0.5);
  EXPECT_NEAR(walk.estimate()->xy.y(), 40.0, 1.5);
  // A fix without a plan is kept for when the walker reaches one.
  MatchedWalk outside;
  EXPECT_EQ(outside.on_fix({0, 10}, 1), FixVerdict::taken);
  outside.set_plan(corridor());
  ASSERT_TRUE(outside.estimate());
  EXPECT_NEAR(outside.estimate()->xy.y(), 10.0, 1.5);
}

// Not placed: the first stride spreads the particles over the corridor, and the walk's shape
// gathers them.
TEST(MatchedWalkTest, AnUnplacedWalkStartsOverTheWholeFloor) {
  MatchedWalk walk;
  walk.set_plan(corridor());
  Eigen::Vector2d raw{100, 100};  // the pipeline's own frame: nowhere on this plan
  PositionEvent e = stride(&raw, 0.7, 0);
  walk.match(e, false);
  ASSERT_TRUE(walk.estimate());
  EXPECT_GT(walk.estimate()->spread_m, 10.0) << "spread over the 60 m corridor";
  EXPECT_LT(std::abs(e.east_m), 1.5);
}
