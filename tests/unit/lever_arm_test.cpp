#include "core/lever_arm.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <vector>

using namespace pdr;

namespace {

// A phone pitched 30 degrees up from flat, turning clockwise (seen from above) at `turn_rad_s`
// while it wobbles about a horizontal axis in whole periods over one second at 100 Hz.
std::vector<ImuFrame> pitched_turning_frames(double turn_rad_s) {
  const Eigen::Vector3d up(0, std::sin(std::numbers::pi / 6), std::cos(std::numbers::pi / 6));
  const Eigen::Vector3d across = Eigen::Vector3d::UnitX();  // horizontal, perpendicular to up
  std::vector<ImuFrame> frames;
  for (int i = 0; i < 100; ++i) {
    ImuFrame f;
    f.t_s = i / 100.0;
    f.acc = 9.81 * up + 1.5 * std::sin(2 * std::numbers::pi * 2 * f.t_s) * up;
    f.gyro = -turn_rad_s * up + 0.8 * std::sin(2 * std::numbers::pi * 3 * f.t_s) * across;
    f.has_gyro = true;
    frames.push_back(f);
  }
  return frames;
}

}  // namespace

TEST(LeverArmTest, TurnRateIsTheRotationAboutTheMeanAccelerationClockwise) {
  EXPECT_NEAR(*turn_rate_rad_s(pitched_turning_frames(0.6)), 0.6, 1e-9);
  EXPECT_NEAR(*turn_rate_rad_s(pitched_turning_frames(-0.25)), -0.25, 1e-9);
}

TEST(LeverArmTest, NoTurnRateWithoutGyroscopeOrGravity) {
  auto frames = pitched_turning_frames(0.6);
  EXPECT_FALSE(turn_rate_rad_s({}).has_value());
  for (auto& f : frames) f.has_gyro = false;
  EXPECT_FALSE(turn_rate_rad_s(frames).has_value());
  frames = pitched_turning_frames(0.6);
  for (auto& f : frames) f.acc.setZero();
  EXPECT_FALSE(turn_rate_rad_s(frames).has_value());
  frames = pitched_turning_frames(0.6);
  frames[3].acc.x() = std::nan("");
  EXPECT_FALSE(turn_rate_rad_s(frames).has_value());
  frames = pitched_turning_frames(0.6);
  frames[3].gyro.x() = std::nan("");  // that frame is left out
  EXPECT_NEAR(*turn_rate_rad_s(frames), 0.6, 0.02);
}

TEST(LeverArmTest, LeadTurnsTowardsTheTurnAndVanishesWithoutSpeed) {
  EXPECT_NEAR(lever_arm_lead_rad(0.3, 1.0, 1.0), std::atan(0.3), 1e-12);
  EXPECT_NEAR(lever_arm_lead_rad(0.3, -1.0, 1.5), -std::atan(0.2), 1e-12);
  EXPECT_EQ(lever_arm_lead_rad(0, 1.0, 1.0), 0);
  EXPECT_EQ(lever_arm_lead_rad(0.3, 1.0, 0), 0);
  EXPECT_EQ(lever_arm_lead_rad(0.3, 1.0, std::nan("")), 0);
  EXPECT_EQ(lever_arm_lead_rad(0.3, std::nan(""), 1.0), 0);
}

TEST(LeverArmTest, StepsHeadedWithTheLeadFollowThePhoneRoundATurn) {
  // A walker at 1.2 m/s turns 90 degrees clockwise on a 2 m radius in 5 steps, the phone 0.3 m
  // ahead. Steps headed where the phone points go where the walker goes; headed with the lead
  // they go where the phone goes, 0.3 * |f_end - f_start| = 0.42 m away from that (within the
  // 1 % the phone's longer path adds to each step).
  const double r = 0.3, radius = 2.0, speed = 1.2;
  const double omega = speed / radius;
  const int steps = 5;
  const double step_s = std::numbers::pi / 2 / omega / steps;
  const auto forward = [](double heading) { return Eigen::Vector2d(std::sin(heading), std::cos(heading)); };
  // Body on the circle centred east of the start, heading north at first.
  const auto body = [&](double heading) {
    return Eigen::Vector2d(radius * (1 - std::cos(heading)), radius * std::sin(heading));
  };
  const double end_heading = omega * steps * step_s;
  const Eigen::Vector2d phone_truth = body(end_heading) + r * forward(end_heading) - r * forward(0);
  Eigen::Vector2d pointed = Eigen::Vector2d::Zero(), led = Eigen::Vector2d::Zero();
  for (int k = 0; k < steps; ++k) {
    const double h0 = omega * k * step_s, h1 = omega * (k + 1) * step_s;
    const double length = (body(h1) - body(h0)).norm();
    const double middle = (h0 + h1) / 2;
    pointed += length * forward(middle);
    led += length * forward(middle + lever_arm_lead_rad(r, omega, length / step_s));
  }
  EXPECT_LT((pointed - body(end_heading)).norm(), 0.01);
  EXPECT_LT((led - phone_truth).norm(), 0.05);
  EXPECT_GT((led - pointed).norm(), 0.4);
}
