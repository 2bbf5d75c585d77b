#include "clients/io/dataset_names.hpp"

#include <gtest/gtest.h>

using namespace pdr;

TEST(DatasetNamesTest, ReadsTyrexFolderNames) {
  const auto t = io::parse_tyrex_name("Jakob_Nexus5_Dist_FrontPocket");
  ASSERT_TRUE(t.has_value());
  EXPECT_EQ(t->user, "Jakob");
  EXPECT_TRUE(t->disturbed);
  EXPECT_EQ(t->mode, (MotionMode{MovementState::Walking, Pose::Pocket}));
  const auto ar = io::parse_tyrex_name("Guillaume_Nexus5_NoDist_AR");
  ASSERT_TRUE(ar.has_value());
  EXPECT_FALSE(ar->disturbed);
  EXPECT_FALSE(ar->mode.has_value());
  EXPECT_FALSE(io::parse_tyrex_name("calib_mag_Nexus5_d1").has_value());
}

TEST(DatasetNamesTest, ReadsOxfordFolderNamesWhateverTheirCase) {
  const auto o = io::parse_oxford_name("Samsung_Dario_Hard_Backpocket_2");
  ASSERT_TRUE(o.has_value());
  EXPECT_EQ(o->user, "Dario");
  EXPECT_EQ(o->pose, Pose::Pocket);
  EXPECT_EQ(io::parse_oxford_name("Samsung_Carmelo_Hard_InHand_1")->pose, Pose::Holding);
  EXPECT_FALSE(io::parse_oxford_name("Samsung_Carmelo_Hard_Purse_1")->pose.has_value());
  EXPECT_FALSE(io::parse_oxford_name("stats.csv").has_value());
}
