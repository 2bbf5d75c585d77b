#include "core/attitude.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "core/angle.hpp"
#include "tests/support/heading_synthetic.hpp"

using namespace pdr;

namespace {

// Device tilted: rolled 20 degrees about the walker's forward axis, pitched 30 about right.
Eigen::Matrix3d tilted() {
  return (Eigen::AngleAxisd(deg_to_rad(20), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(deg_to_rad(30), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

// One stride of a phone gripped in a hand that swings about the shoulder (about the world x axis,
// z up) at 100 Hz: arm angle mean_deg + amplitude_deg * sin(2 pi t / period_s) from hanging
// straight down, the phone `arm_m` below the shoulder and turned by `grip` in the hand. The
// walker's constant velocity adds no acceleration. `true_up` gets the up direction in device axes
// averaged over the frames, as the stride's readings are.
std::vector<ImuFrame> swinging_stride(const Eigen::Matrix3d& grip, double mean_deg, Eigen::Vector3d& true_up) {
  const double period_s = 1.2, amplitude = deg_to_rad(35), arm_m = 0.65, g = 9.81;
  const double w = 2 * std::numbers::pi / period_s;
  std::vector<ImuFrame> frames;
  true_up.setZero();
  for (int k = 0; k <= 120; ++k) {
    const double t = k * 0.01;
    const double angle = deg_to_rad(mean_deg) + amplitude * std::sin(w * t);
    const double rate = amplitude * w * std::cos(w * t), rate_dot = -amplitude * w * w * std::sin(w * t);
    const Eigen::Vector3d along(0, std::cos(angle), std::sin(angle)), inward(0, -std::sin(angle), std::cos(angle));
    const Eigen::Vector3d specific_force = arm_m * (rate_dot * along + rate * rate * inward) + Eigen::Vector3d(0, 0, g);
    const Eigen::Matrix3d device_to_world =
        Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitX()).toRotationMatrix() * grip;
    ImuFrame f;
    f.t_s = t;
    f.acc = device_to_world.transpose() * specific_force;
    f.gyro = grip.transpose() * Eigen::Vector3d(rate, 0, 0);
    f.has_gyro = true;
    frames.push_back(f);
    true_up += device_to_world.transpose() * Eigen::Vector3d::UnitZ();
  }
  true_up.normalize();
  return frames;
}

double angle_between(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0));
}

}  // namespace

TEST(AttitudeTest, MeanAccelerationOverAStrideIsGravity) {
  synthetic::SyntheticWalk walk;
  walk.device_in_walker = tilted();
  const auto frames = walk.stride(0);
  const auto up = up_from_mean_acc(frames);
  ASSERT_TRUE(up);
  const Eigen::Vector3d true_up = walk.device_to_enu().transpose() * Eigen::Vector3d::UnitZ();
  EXPECT_LT(std::acos(std::min(1.0, up->dot(true_up))), deg_to_rad(0.5));
}

TEST(AttitudeTest, MeanAccelerationRejectsEmptyAndNonFinite) {
  EXPECT_FALSE(up_from_mean_acc({}));
  std::vector<ImuFrame> frames(3);
  for (auto& f : frames) f.acc = {0, 0, 9.81};
  frames[1].acc.x() = std::nan("");
  EXPECT_FALSE(up_from_mean_acc(frames));
  for (auto& f : frames) f.acc = {0, 0.1, 0};  // free fall
  EXPECT_FALSE(up_from_mean_acc(frames));
}

TEST(AttitudeTest, GyroStabilisedMeanRemovesTheSwingingHandsCentripetalTilt) {
  const Eigen::Matrix3d grip = tilted();
  for (double mean_deg : {0.0, 15.0, -20.0}) {
    Eigen::Vector3d true_up;
    const auto frames = swinging_stride(grip, mean_deg, true_up);
    const auto plain = up_from_mean_acc(frames);
    const auto stabilised = up_from_gyro_stabilised_mean(frames);
    ASSERT_TRUE(plain && stabilised) << mean_deg;
    EXPECT_LT(angle_between(*stabilised, true_up), deg_to_rad(0.2)) << mean_deg;
    // The plain mean leans towards the shoulder, by more the further the arm's mean is from hanging.
    if (mean_deg != 0) {
      EXPECT_GT(angle_between(*plain, true_up), deg_to_rad(2)) << mean_deg;
    }
  }
}

TEST(AttitudeTest, GyroStabilisedMeanOfAStillPhoneIsThePlainMean) {
  synthetic::SyntheticWalk walk;
  walk.device_in_walker = tilted();
  auto frames = walk.stride(0);
  for (auto& f : frames) {
    f.gyro.setZero();
    f.has_gyro = true;
  }
  const auto plain = up_from_mean_acc(frames);
  const auto stabilised = up_from_gyro_stabilised_mean(frames);
  ASSERT_TRUE(plain && stabilised);
  EXPECT_LT(angle_between(*plain, *stabilised), 1e-9);
}

TEST(AttitudeTest, GyroStabilisedMeanNeedsAGyroscopeAndContiguousFrames) {
  Eigen::Vector3d true_up;
  const auto frames = swinging_stride(Eigen::Matrix3d::Identity(), 10, true_up);
  EXPECT_FALSE(up_from_gyro_stabilised_mean({}));
  auto no_gyro = frames;
  no_gyro[40].has_gyro = false;
  EXPECT_FALSE(up_from_gyro_stabilised_mean(no_gyro));
  auto nan_gyro = frames;
  nan_gyro[40].gyro.y() = std::nan("");
  EXPECT_FALSE(up_from_gyro_stabilised_mean(nan_gyro));
  auto gap = frames;
  for (std::size_t k = 60; k < gap.size(); ++k) gap[k].t_s += 0.5;
  EXPECT_FALSE(up_from_gyro_stabilised_mean(gap));
  auto backwards = frames;
  backwards[50].t_s = backwards[48].t_s;
  EXPECT_FALSE(up_from_gyro_stabilised_mean(backwards));
}

TEST(AttitudeTest, HeadingOfDeviceAxisMatchesTheWalkerHeading) {
  for (double heading_deg : {-170.0, -90.0, 0.0, 35.0, 120.0, 179.0}) {
    synthetic::SyntheticWalk walk;
    walk.heading_rad = deg_to_rad(heading_deg);
    walk.device_in_walker = tilted();
    const Eigen::Matrix3d to_device = walk.device_to_enu().transpose();
    const auto axes = earth_axes(to_device * Eigen::Vector3d::UnitZ(), to_device * walk.field_enu_ut);
    ASSERT_TRUE(axes);
    // The walker's forward axis, seen in device axes.
    const Eigen::Vector3d forward = walk.device_in_walker.transpose() * Eigen::Vector3d::UnitY();
    const auto h = heading_of(*axes, forward);
    ASSERT_TRUE(h);
    EXPECT_NEAR(wrap_angle(*h - walk.heading_rad), 0, 1e-9) << heading_deg;
    EXPECT_NEAR(axes->east.cross(axes->north).dot(axes->up), 1, 1e-12);
  }
}

TEST(AttitudeTest, EarthAxesNeedAHorizontalField) {
  EXPECT_FALSE(earth_axes({0, 0, 1}, {0, 0, -50}));  // field straight down: no east
  EXPECT_FALSE(earth_axes({0, 0, 1}, {0, std::nan(""), -50}));
  EarthAxes axes;
  EXPECT_FALSE(heading_of(axes, {0, 0, 1}));  // vertical vector: no heading
}

TEST(AttitudeTest, FilterTracksRotationAboutTheVertical) {
  AttitudeFilter filter;
  const Eigen::Matrix3d tilt = tilted();
  const Eigen::Vector3d up_device = tilt.transpose() * Eigen::Vector3d::UnitZ();
  const double rate = 0.5;  // rad/s counterclockwise about the vertical
  for (int i = 0; i <= 400; ++i) {
    ImuFrame f;
    f.t_s = i * 0.01;
    f.acc = 9.81 * up_device;   // still phone: gravity only
    f.gyro = rate * up_device;  // turning about the vertical
    f.has_gyro = true;
    filter.update(f);
  }
  ASSERT_TRUE(filter.initialised());
  EXPECT_NEAR(filter.vertical_rotation_rad(), rate * 4.0, 1e-6);
  EXPECT_LT(std::acos(std::min(1.0, filter.up_in_device().dot(up_device))), deg_to_rad(0.1));
}

TEST(AttitudeTest, FilterPullsAWrongTiltTowardsGravity) {
  AttitudeFilter filter;
  ImuFrame f;
  f.has_gyro = true;
  f.acc = {0, 0, 9.81};
  filter.update(f);
  // The phone is now tilted by 30 degrees but the gyro missed it: the filter converges with
  // a time constant of 1 / gain = 1 s.
  const Eigen::Vector3d up(0, std::sin(deg_to_rad(30)), std::cos(deg_to_rad(30)));
  for (int i = 1; i <= 500; ++i) {
    f.t_s = i * 0.01;
    f.acc = 9.81 * up;
    filter.update(f);
  }
  EXPECT_LT(std::acos(std::min(1.0, filter.up_in_device().dot(up))), deg_to_rad(1));
  // NaN readings are skipped, never absorbed.
  f.t_s += 0.01;
  f.gyro.x() = std::nan("");
  filter.update(f);
  EXPECT_TRUE(filter.up_in_device().allFinite());
}
