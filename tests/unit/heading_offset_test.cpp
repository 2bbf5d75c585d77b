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
  ASSERT_TRUE(offset.state().forward_device);
  EXPECT_LT((*offset.state().forward_device - Eigen::Vector3d(0, 1, 0)).norm(), 1e-9);
}

TEST(HeadingOffsetTest, CallingFollowsTheLearntForwardNotTheTiltedLongAxis) {
  // At the ear: the long axis (y) 50 degrees from vertical, the screen facing the head.
  // The walker goes along the phone's +x (the left ear); the offset, once learnt, gives the
  // walking heading however the phone rolls about that axis, which moves the heading of -y.
  const auto ear_axes = [](double heading_rad, double roll_rad) {
    // Device axes in the walker's (right, forward, up): x forward and up, y up and back, z right.
    const Eigen::Matrix3d tilt = (Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitY()) *
                                  Eigen::AngleAxisd(deg_to_rad(50), Eigen::Vector3d::UnitX()))
                                     .toRotationMatrix();
    const Eigen::Matrix3d device_in_walker = tilt * (Eigen::Matrix3d() << 0, 0, 1, 1, 0, 0, 0, 1, 0).finished();
    const Eigen::Matrix3d device_to_enu =
        Eigen::AngleAxisd(-heading_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix() * device_in_walker;
    EarthAxes axes;
    axes.east = device_to_enu.transpose() * Eigen::Vector3d::UnitX();
    axes.north = device_to_enu.transpose() * Eigen::Vector3d::UnitY();
    axes.up = device_to_enu.transpose() * Eigen::Vector3d::UnitZ();
    return axes;
  };
  HeadingOffset offset;
  std::optional<double> h;
  for (int i = 0; i < 40; ++i) {
    const double heading = deg_to_rad(7.0 * i);
    h = offset.update(Pose::Calling, ear_axes(heading, 0), heading);
  }
  for (double roll_deg : {-20.0, 0.0, 20.0}) {
    h = offset.update(Pose::Calling, ear_axes(deg_to_rad(100), deg_to_rad(roll_deg)), std::nullopt);
    ASSERT_TRUE(h);
    EXPECT_NEAR(rad_to_deg(wrap_angle(*h - deg_to_rad(100))), 0, 1) << roll_deg;
  }
}

TEST(HeadingOffsetTest, LearnsAConstantOffsetAndForgetsItOnAPoseChange) {
  HeadingOffset offset;
  // The walker goes 20 degrees left of where the screen points, whatever the heading. After
  // three windows the zero-offset prior weighs about 1%.
  const int strides = 3 * kDefaultHeadingOffsetSettings.window_strides;
  std::optional<double> h;
  for (int i = 0; i < strides; ++i) {
    const double device = deg_to_rad(3.0 * i);
    h = offset.update(Pose::Holding, flat_axes(device), device - deg_to_rad(20));
  }
  // Learnt: the walking direction in device axes, 20 degrees anticlockwise of +y.
  ASSERT_TRUE(offset.state().forward_device);
  EXPECT_LT(
      (*offset.state().forward_device - Eigen::Vector3d(-std::sin(deg_to_rad(20)), std::cos(deg_to_rad(20)), 0)).norm(),
      0.01);
  EXPECT_NEAR(rad_to_deg(wrap_angle(*h - deg_to_rad(3.0 * (strides - 1) - 20))), 0, 0.5);

  // Swinging: no prior, so nothing until a reference arrives, then that reference's offset.
  EXPECT_FALSE(offset.update(Pose::Swinging, flat_axes(0), std::nullopt));
  EXPECT_EQ(offset.state().strides_learnt, 0);
  const auto first = offset.update(Pose::Swinging, flat_axes(0), deg_to_rad(-50));
  ASSERT_TRUE(first);
  EXPECT_NEAR(rad_to_deg(*first), -50, 1e-9);
}

TEST(HeadingOffsetTest, APocketPoseStartsFromTheCarriedHeadingNotFromOneReference) {
  HeadingOffset offset;
  // The gyro carried the walker's heading (30 degrees) into the pocket; the first reference
  // stride is 60 degrees off. Seeded with 10 strides' weight, the learnt heading moves a
  // 11th of the way: atan of sin(60) / (10 + cos(60)) = 4.7 degrees, not 60.
  const auto h = offset.update(Pose::Pocket, flat_axes(0), deg_to_rad(90), deg_to_rad(30));
  ASSERT_TRUE(h);
  EXPECT_NEAR(rad_to_deg(*h), 30 + rad_to_deg(std::atan2(std::sin(deg_to_rad(60)), 10 + std::cos(deg_to_rad(60)))),
              1e-6);
  EXPECT_EQ(offset.state().strides_learnt, kDefaultHeadingOffsetSettings.prior_strides + 1);
  // The carried heading seeds only a pose that starts: the pocket's own strides go on learning.
  const auto next = offset.update(Pose::Pocket, flat_axes(0), std::nullopt, deg_to_rad(-100));
  ASSERT_TRUE(next);
  EXPECT_NEAR(*next, *h, 1e-9);
  // Held in front the screen's prior wins over the carried heading: +y is the walking
  // direction there whatever the previous pose did.
  const auto held = offset.update(Pose::Holding, flat_axes(deg_to_rad(45)), std::nullopt, deg_to_rad(-100));
  ASSERT_TRUE(held);
  EXPECT_NEAR(rad_to_deg(*held), 45, 1e-6);
}

TEST(HeadingOffsetTest, IgnoresNonFiniteReferences) {
  HeadingOffset offset;
  const auto h = offset.update(Pose::Calling, flat_axes(0), std::nan(""));
  ASSERT_TRUE(h);
  EXPECT_EQ(offset.state().strides_learnt, kDefaultHeadingOffsetSettings.prior_strides);
}
