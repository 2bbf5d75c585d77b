#include "core/magnetic_reference_tracker.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "core/angle.hpp"

using namespace pdr;

TEST(MagneticReferenceTrackerTest, NoReferenceBeforeEnoughStrides) {
  MagneticReferenceTracker tracker({.window_strides = 8, .min_strides = 3});
  tracker.add({45, deg_to_rad(60)});
  tracker.add({45, deg_to_rad(60)});
  EXPECT_FALSE(tracker.reference());
  tracker.add({std::nan(""), deg_to_rad(60)});  // not counted
  EXPECT_FALSE(tracker.reference());
  tracker.add({45, deg_to_rad(60)});
  ASSERT_TRUE(tracker.reference());
  tracker.reset();
  EXPECT_FALSE(tracker.reference());
}

TEST(MagneticReferenceTrackerTest, MediansIgnoreAMinorityOfDisturbedStrides) {
  MagneticReferenceTracker tracker({.window_strides = 9, .min_strides = 1});
  // Five clean strides around 45 uT and 60 degrees, four past a magnet.
  for (double field : {44.0, 46.0, 45.0, 44.5, 45.5}) tracker.add({field, deg_to_rad(60)});
  for (double field : {80.0, 90.0, 20.0, 75.0}) tracker.add({field, deg_to_rad(30)});
  const auto r = tracker.reference();
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->field_ut, 45.5, 1e-9);  // sorted: 20 44 44.5 45 [45.5] 46 75 80 90
  EXPECT_NEAR(rad_to_deg(r->dip_rad), 60, 1e-9);
}

TEST(MagneticReferenceTrackerTest, TheWindowFollowsANewPlace) {
  MagneticReferenceTracker tracker({.window_strides = 4, .min_strides = 1});
  for (int i = 0; i < 4; ++i) tracker.add({45, deg_to_rad(60)});
  for (int i = 0; i < 4; ++i) tracker.add({50, deg_to_rad(65)});  // the older four leave
  const auto r = tracker.reference();
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->field_ut, 50, 1e-9);
  EXPECT_NEAR(rad_to_deg(r->dip_rad), 65, 1e-9);
}
