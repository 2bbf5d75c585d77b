#include "core/motion_mode.hpp"

#include <gtest/gtest.h>

using namespace pdr;

TEST(MotionModeTest, NamesRoundTripCaseInsensitively) {
  for (auto s : kAllStates) EXPECT_EQ(parse_movement_state(to_string(s)), s);
  for (auto p : kAllPoses) EXPECT_EQ(parse_pose(to_string(p)), p);
  EXPECT_EQ(parse_pose("pocket"), Pose::Pocket);
  EXPECT_EQ(parse_movement_state("UPSTAIRS"), MovementState::Upstairs);
  EXPECT_FALSE(parse_pose("purse").has_value());
  EXPECT_FALSE(parse_movement_state("").has_value());
}

TEST(MotionModeTest, OnlySwingingAndPocketPeaksAreStrides) {
  EXPECT_TRUE(peak_is_stride(Pose::Swinging));
  EXPECT_TRUE(peak_is_stride(Pose::Pocket));
  EXPECT_FALSE(peak_is_stride(Pose::Holding));
  EXPECT_FALSE(peak_is_stride(Pose::Calling));
}
