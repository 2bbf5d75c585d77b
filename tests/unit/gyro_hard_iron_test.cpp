// The hard iron from the gyroscope's turns: synthetic phones whose true field, attitude and
// offset are known.
#include "core/gyro_hard_iron.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace pdr {
namespace {

// Device to world (east, north, up): a phone pitched up by `pitch_rad` (screen towards the
// walker), turning about the vertical at `yaw_rate_rad_s`, swaying by `sway_rad` at the step
// rate, as a phone held in front while walking loops does.
Eigen::Matrix3d attitude(double t_s, double yaw_rate_rad_s, double pitch_rad, double sway_rad) {
  const double yaw = yaw_rate_rad_s * t_s;
  const double step = 2 * M_PI * 1.8 * t_s;
  return (Eigen::AngleAxisd(-yaw, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch_rad + sway_rad * std::sin(step), Eigen::Vector3d::UnitX()) *
          Eigen::AngleAxisd(sway_rad * std::cos(step), Eigen::Vector3d::UnitY()))
      .toRotationMatrix();
}

// 100 Hz frames of a phone in a field of 20 uT north and 40 uT down, read with `offset_ut`.
std::vector<ImuFrame> walk(double seconds, const Eigen::Vector3d& offset_ut, double yaw_rate_rad_s, double sway_rad) {
  const Eigen::Vector3d field_world(0, 20, -40);
  const double dt = 0.01;
  std::vector<ImuFrame> frames;
  for (int k = 0; k * dt < seconds; ++k) {
    const double t = k * dt;
    const Eigen::Matrix3d r0 = attitude(t, yaw_rate_rad_s, 0.6, sway_rad);
    const Eigen::Matrix3d r1 = attitude(t + dt, yaw_rate_rad_s, 0.6, sway_rad);
    const Eigen::AngleAxisd turn(Eigen::Matrix3d(r0.transpose() * r1));  // body frame, over dt
    ImuFrame f;
    f.t_s = t;
    f.gyro = turn.axis() * turn.angle() / dt;
    f.mag = r0.transpose() * field_world + offset_ut;
    f.acc = r0.transpose() * Eigen::Vector3d(0, 0, 9.81);
    f.has_gyro = f.has_mag = true;
    frames.push_back(f);
  }
  return frames;
}

TEST(GyroHardIronTest, FindsAnOffsetOfHundredsOfMicroteslaFromLoopsWalkedWithAPhoneInFront) {
  const Eigen::Vector3d offset(60, -55, 410);  // the tyrex phone's, about
  GyroHardIron g;
  for (const auto& f : walk(90, offset, 0.6, 0.05)) g.update(f);
  ASSERT_TRUE(g.converged());
  EXPECT_EQ(g.state().pinned_directions, 3);
  EXPECT_LT((g.state().offset_ut - offset).norm(), 3.0);
  EXPECT_GT(g.state().rotation_seen_deg, 90 * 0.6 * 180 / M_PI);
  EXPECT_LT(g.state().variance_ratio, 0.01);
}

TEST(GyroHardIronTest, TurnsAboutOneAxisPinTheOffsetAcrossItWhereTheHeadingNeedsIt) {
  const Eigen::Vector3d offset(30, -20, 50);
  GyroHardIron g;
  const auto frames = walk(60, offset, 0.6, 0.0);  // no sway: every turn about the vertical
  for (const auto& f : frames) g.update(f);
  ASSERT_TRUE(g.converged());
  EXPECT_EQ(g.state().pinned_directions, 2);
  // The error lies along the vertical, which a phone that keeps its tilt does not head by.
  const Eigen::Vector3d up = attitude(0, 0, 0.6, 0).transpose() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d error = g.state().offset_ut - offset;
  EXPECT_LT((error - error.dot(up) * up).norm(), 1.0);
}

TEST(GyroHardIronTest, LeavesAStreamTheSystemCalibratedAlone) {
  GyroHardIron g;
  for (const auto& f : walk(60, Eigen::Vector3d::Zero(), 0.6, 0.05)) g.update(f);
  EXPECT_LT(g.state().offset_ut.norm(), 1.0);
  // Nothing to remove: the field's strength is as steady as it can be already.
  EXPECT_FALSE(g.state().steadier);
  EXPECT_FALSE(g.converged());
}

TEST(GyroHardIronTest, AWalkStraightOnPinsNothing) {
  GyroHardIron g;
  for (const auto& f : walk(30, Eigen::Vector3d(60, -55, 410), 0.0, 0.0)) g.update(f);
  EXPECT_FALSE(g.converged());
  EXPECT_EQ(g.state().pairs, 0u);
}

TEST(GyroHardIronTest, AMagnetPassedOnceConvergedDoesNotMoveTheOffset) {
  const Eigen::Vector3d offset(60, -55, 410);
  auto frames = walk(120, offset, 0.6, 0.05);
  for (auto& f : frames) {
    if (f.t_s > 80 && f.t_s < 83) f.mag += Eigen::Vector3d(25, -10, 30) * std::sin(M_PI * (f.t_s - 80) / 3);
  }
  GyroHardIron g;
  for (const auto& f : frames) g.update(f);
  ASSERT_TRUE(g.converged());
  EXPECT_GT(g.state().pairs_left_out, 0u);
  EXPECT_LT((g.state().offset_ut - offset).norm(), 3.0);
}

TEST(GyroHardIronTest, HostileFramesAreSkippedAndRestartTheIntegration) {
  auto frames = walk(90, Eigen::Vector3d(60, -55, 410), 0.6, 0.05);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t i = 0; i < frames.size(); i += 97) frames[i].mag.x() = nan;
  for (std::size_t i = 50; i < frames.size(); i += 131) frames[i].gyro.z() = nan;
  for (std::size_t i = 20; i < frames.size(); i += 211) frames[i].has_gyro = false;
  frames[3000].t_s = frames[2999].t_s;  // a repeated time
  GyroHardIron g;
  for (const auto& f : frames) g.update(f);
  ASSERT_TRUE(g.converged());
  EXPECT_TRUE(g.state().offset_ut.allFinite());
  EXPECT_LT((g.state().offset_ut - Eigen::Vector3d(60, -55, 410)).norm(), 3.0);
  g.reset();
  EXPECT_FALSE(g.converged());
  EXPECT_EQ(g.state().pairs, 0u);
}

TEST(GyroHardIronTest, ASeededOffsetIsUsedOnceTheStreamShowsItSteadiesTheField) {
  const Eigen::Vector3d offset(60, -55, 410);
  GyroHardIron g;
  g.seed(offset);
  EXPECT_EQ(g.state().pinned_directions, 3);
  EXPECT_LT((g.state().offset_ut - offset).norm(), 1e-3);  // the zero prior pulls it by nothing more
  EXPECT_FALSE(g.converged());                             // no reading of this stream yet
  for (const auto& f : walk(5, offset, 0.6, 0.05)) g.update(f);
  ASSERT_TRUE(g.converged());
  EXPECT_LT((g.state().offset_ut - offset).norm(), 1.0);
  g.seed(Eigen::Vector3d(std::numeric_limits<double>::quiet_NaN(), 0, 0));  // ignored
  EXPECT_TRUE(g.state().offset_ut.allFinite());
}

TEST(GyroHardIronTest, RefusesSettingsThatAreNotPositive) {
  GyroHardIronSettings s;
  s.lag_s = 0;
  EXPECT_THROW(GyroHardIron{s}, std::invalid_argument);
  s = {};
  s.memory_s = std::numeric_limits<double>::infinity();
  EXPECT_THROW(GyroHardIron{s}, std::invalid_argument);
}

}  // namespace
}  // namespace pdr
