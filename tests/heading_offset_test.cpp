#include "core/heading_offset.hpp"

#include <gtest/gtest.h>

#include "core/angle.hpp"

using namespace pdr;

namespace {

// A flat phone whose +y points at `device_heading_rad` (clockwise from north).
EarthAxes flat_axes(double device_heading_rad) {
  EarthAxes axes;
  axes.up = {0, 0, 1};
  axes.north = {-std::sin(device_heading_rad), std::cos(device_heading_rad), 0};
  axes.east = axes.north.cross(axes.up);
  return axes;
}

}  // namespace

TEST(HeadingOffsetTest, HoldingStartsFromTheScreenAxis) {
  HeadingOffset offset;
  const auto h = offset.update(Pose::Holding, flat_axes(deg_to_rad(30)), std::nullopt);
  ASSERT_TRUE(h);
  EXPECT_NEAR(rad_to_deg(*h), 30, 1e-9);
  EXPECT_EQ(offset.state().device_axis, Eigen::Vector3d(0, 1, 0));
}

TEST(HeadingOffsetTest, LearnsAConstantOffsetAndForgetsItOnAPoseChange) {
  HeadingOffset offset;
  // The walker goes 20 degrees left of where the screen points, whatever the heading.
  std::optional<double> h;
  for (int i = 0; i < 100; ++i) {
    const double device = deg_to_rad(3.0 * i);
    h = offset.update(Pose::Holding, flat_axes(device), device - deg_to_rad(20));
  }
  ASSERT_TRUE(offset.state().offset_rad);
  EXPECT_NEAR(rad_to_deg(*offset.state().offset_rad), 20, 0.5);
  EXPECT_NEAR(rad_to_deg(wrap_angle(*h - deg_to_rad(3.0 * 99 - 20))), 0, 0.5);

  // Swinging: no prior, so nothing until a reference arrives, then that reference's offset.
  EXPECT_FALSE(offset.update(Pose::Swinging, flat_axes(0), std::nullopt));
  EXPECT_EQ(offset.state().strides_learnt, 0);
  const auto first = offset.update(Pose::Swinging, flat_axes(0), deg_to_rad(-50));
  ASSERT_TRUE(first);
  EXPECT_NEAR(rad_to_deg(*first), -50, 1e-9);
}

TEST(HeadingOffsetTest, IgnoresNonFiniteReferences) {
  HeadingOffset offset;
  const auto h = offset.update(Pose::Calling, flat_axes(0), std::nan(""));
  ASSERT_TRUE(h);
  EXPECT_EQ(offset.state().strides_learnt, kDefaultHeadingOffsetSettings.prior_strides);
}
