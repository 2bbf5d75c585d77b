#include "core/magnetic_disturbance.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "core/angle.hpp"

using namespace pdr;

TEST(MagneticDisturbanceTest, FieldGeometryGivesStrengthAndDip) {
  const auto g = field_geometry({0, 20, -40}, {0, 0, 2});
  ASSERT_TRUE(g);
  EXPECT_NEAR(g->field_ut, std::sqrt(2000.0), 1e-9);
  EXPECT_NEAR(rad_to_deg(g->dip_rad), rad_to_deg(std::atan2(40, 20)), 1e-9);
  EXPECT_FALSE(field_geometry({0, 0, 0}, {0, 0, 1}));
  EXPECT_FALSE(field_geometry({0, std::nan(""), 1}, {0, 0, 1}));
}

TEST(MagneticDisturbanceTest, StrengthOrDipOffTheReferenceIsDisturbed) {
  const MagneticDisturbance detector({45, deg_to_rad(60)});
  EXPECT_FALSE(detector.assess({47, deg_to_rad(62)}).disturbed);
  const auto stronger = detector.assess({55, deg_to_rad(60)});
  EXPECT_TRUE(stronger.disturbed);
  EXPECT_NEAR(stronger.field_deviation_ut, 10, 1e-9);
  EXPECT_NEAR(stronger.severity, 2, 1e-9);
  EXPECT_TRUE(detector.assess({45, deg_to_rad(70)}).disturbed);
  EXPECT_TRUE(detector.assess({std::nan(""), 0}).disturbed);
}
