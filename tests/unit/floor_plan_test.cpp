#include "core/floor_plan.hpp"

#include <gtest/gtest.h>

using namespace pdr;

namespace {

// A 20 x 10 m floor with a 4 x 4 m courtyard cut out (a hole in the outline) and one 5 x 5 m shop.
FloorPlan floor() {
  const Ring outer{{0, 0}, {20, 0}, {20, 10}, {0, 10}};
  const Ring courtyard{{8, 3}, {12, 3}, {12, 7}, {8, 7}};
  const Ring shop{{14, 0}, {19, 0}, {19, 5}, {14, 5}};
  return FloorPlan({outer, courtyard}, {{shop}});
}

}  // namespace

TEST(FloorPlanTest, CorridorsAreInsideTheOutlineOutsideItsHolesAndTheRooms) {
  const FloorPlan plan = floor();
  EXPECT_TRUE(plan.in_corridor({2, 5}));
  EXPECT_FALSE(plan.in_corridor({10, 5}));  // the courtyard
  EXPECT_FALSE(plan.in_corridor({16, 2}));  // in the shop
  EXPECT_TRUE(plan.inside_outline({16, 2}));
  EXPECT_FALSE(plan.in_corridor({25, 5}));
  EXPECT_FALSE(plan.in_corridor({-1, 5}));
}

TEST(FloorPlanTest, TheOutlineAndItsHolesAreOutlineWallsTheRoomsRoomWalls) {
  const FloorPlan plan = floor();
  EXPECT_EQ(plan.crossing({2, 5}, {6, 5}), WallKind::none);
  EXPECT_EQ(plan.crossing({6, 5}, {9, 5}), WallKind::outline);  // into the courtyard
  EXPECT_EQ(plan.crossing({16, 7}, {16, 3}), WallKind::room);   // into the shop
  EXPECT_EQ(plan.crossing({19.5, 5}, {21, 5}), WallKind::outline);
  EXPECT_EQ(plan.walls().size(), 12u);
}
