#include "core/pca_heading.hpp"

#include <gtest/gtest.h>

#include "core/angle.hpp"
#include "tests/support/heading_synthetic.hpp"

using namespace pdr;

namespace {

EarthAxes axes_of(const synthetic::SyntheticWalk& walk) {
  const Eigen::Matrix3d to_device = walk.device_to_enu().transpose();
  return *earth_axes(to_device * Eigen::Vector3d::UnitZ(), to_device * walk.field_enu_ut);
}

double error_deg(double a, double b) { return std::abs(rad_to_deg(wrap_angle(a - b))); }

}  // namespace

TEST(PcaHeadingTest, PrincipalHorizontalAxisNearestTheReference) {
  const double heading = deg_to_rad(40);
  std::vector<Eigen::Vector2d> acc;
  for (int i = 0; i < 120; ++i) {
    const double a = 1.5 * std::sin(i * 0.1);
    const double lateral = 0.3 * std::cos(i * 0.05);
    acc.emplace_back(a * std::sin(heading) + lateral * std::cos(heading),
                     a * std::cos(heading) - lateral * std::sin(heading));
  }
  EXPECT_LT(error_deg(*pca_heading(acc, deg_to_rad(10)), heading), 0.5);
  EXPECT_LT(error_deg(*pca_heading(acc, deg_to_rad(200)), heading + std::numbers::pi), 0.5);
  EXPECT_FALSE(pca_heading(std::span(acc).first(2), 0));
  acc[5].x() = std::nan("");
  EXPECT_FALSE(pca_heading(acc, 0));
}

TEST(PcaHeadingTest, PcaGaFindsTheRightVectorForATiltedHeldPhone) {
  synthetic::SyntheticWalk walk;
  walk.heading_rad = deg_to_rad(-120);
  walk.device_in_walker = Eigen::AngleAxisd(deg_to_rad(25), Eigen::Vector3d::UnitX()).toRotationMatrix();
  const auto frames = walk.stride(0);
  const auto r = pca_ga_heading(frames, axes_of(walk), Pose::Holding);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->cue, AmbiguityCue::ScreenForward);
  EXPECT_LT(error_deg(r->heading_rad, walk.heading_rad), 0.5);
  EXPECT_GE(r->eigenvalues(0), r->eigenvalues(1));
  EXPECT_GE(r->eigenvalues(1), r->eigenvalues(2));
}

TEST(PcaHeadingTest, CallingPhoneFacesForwardWithItsBottom) {
  synthetic::SyntheticWalk walk;
  walk.heading_rad = deg_to_rad(75);
  // At the ear: the phone stands on its side (turned 90 degrees about the walker's forward
  // axis), then turns its top from forward to up and 45 degrees back.
  walk.device_in_walker = Eigen::Matrix3d(Eigen::AngleAxisd(deg_to_rad(135), Eigen::Vector3d::UnitX()) *
                                          Eigen::AngleAxisd(deg_to_rad(90), Eigen::Vector3d::UnitY()));
  const auto r = pca_ga_heading(walk.stride(0), axes_of(walk), Pose::Calling);
  ASSERT_TRUE(r);
  const Eigen::Vector3d minus_y_in_walker = walk.device_in_walker * -Eigen::Vector3d::UnitY();
  ASSERT_GT(minus_y_in_walker.y(), 0) << "the synthetic pose must have the bottom forward";
  EXPECT_LT(error_deg(r->heading_rad, walk.heading_rad), 0.5);
}

TEST(PcaHeadingTest, PocketSignFollowsTheLargerThighRotation) {
  synthetic::SyntheticWalk walk;
  walk.heading_rad = deg_to_rad(10);
  // Upright in the pocket, screen facing forward, upside down: device y down, z forward.
  walk.device_in_walker = Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitX()).toRotationMatrix() *
                          Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  walk.thigh_peak_rad_s = 3.0;
  walk.thigh_trough_rad_s = -1.5;
  const auto forward = pca_ga_heading(walk.stride(0), axes_of(walk), Pose::Pocket);
  ASSERT_TRUE(forward);
  EXPECT_EQ(forward->cue, AmbiguityCue::ThighFlexion);
  EXPECT_LT(error_deg(forward->heading_rad, walk.heading_rad), 0.5);
  EXPECT_NEAR(forward->cue_margin, 1.5 / 4.5, 0.02);
  // A rotation that is larger backwards means the phone sits the other way round.
  walk.thigh_peak_rad_s = 1.5;
  walk.thigh_trough_rad_s = -3.0;
  const auto reversed = pca_ga_heading(walk.stride(0), axes_of(walk), Pose::Pocket);
  ASSERT_TRUE(reversed);
  EXPECT_LT(error_deg(reversed->heading_rad, walk.heading_rad + std::numbers::pi), 0.5);
  // The synthetic thigh moves as a front pocket's does: the arm-swing cue, which RightVectorVote
  // weighs against the thigh's to tell a back pocket, agrees with it both ways round.
  EXPECT_TRUE(forward->arm_swing_agrees && reversed->arm_swing_agrees);
  EXPECT_GT(forward->arm_swing_margin, 0.02);
}

TEST(PcaHeadingTest, SwingingSignFromTheArmRotationWhateverTheGrip) {
  // Two grips of a hanging phone: along the arm upside down (y down, screen facing out to
  // the right), and sideways (x down, y forward). The paper's which-hand cue needs x along
  // the arm; the arm's rotation does not care.
  const Eigen::Matrix3d upside_down = (Eigen::Matrix3d() << 0, 0, 1, -1, 0, 0, 0, -1, 0).finished();
  const Eigen::Matrix3d sideways = (Eigen::Matrix3d() << 0, 0, 1, 0, 1, 0, -1, 0, 0).finished();
  for (const Eigen::Matrix3d& grip : {upside_down, sideways}) {
    ASSERT_NEAR(grip.determinant(), 1, 1e-12);
    synthetic::SyntheticWalk walk;
    walk.heading_rad = deg_to_rad(-35);
    walk.device_in_walker = grip;
    walk.arm_rate_rad_s = 0.8;
    const auto r = pca_ga_heading(walk.stride(0), axes_of(walk), Pose::Swinging);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->cue, AmbiguityCue::ArmSwing);
    EXPECT_LT(error_deg(r->heading_rad, walk.heading_rad), 0.5);
    EXPECT_GT(r->cue_margin, 0.5);
  }
}

TEST(PcaHeadingTest, SwingAxisIsTheArmsRotationAxisWhateverTheAccelerations) {
  // A swinging hand whose sideways acceleration outgrows the forward one: the accelerations'
  // smallest axis is then forward, and PCA-GA is 90 degrees off. The arm still turns about the
  // walker's right, and the swing axis finds it in either grip.
  const Eigen::Matrix3d upside_down = (Eigen::Matrix3d() << 0, 0, 1, -1, 0, 0, 0, -1, 0).finished();
  const Eigen::Matrix3d sideways = (Eigen::Matrix3d() << 0, 0, 1, 0, 1, 0, -1, 0, 0).finished();
  for (const Eigen::Matrix3d& grip : {upside_down, sideways}) {
    synthetic::SyntheticWalk walk;
    walk.heading_rad = deg_to_rad(-35);
    walk.device_in_walker = grip;
    walk.arm_rate_rad_s = 0.8;
    walk.lateral_amplitude = 2.0;
    const auto frames = walk.stride(0);
    const auto pca_ga = pca_ga_heading(frames, axes_of(walk), Pose::Swinging);
    ASSERT_TRUE(pca_ga);
    EXPECT_GT(error_deg(pca_ga->heading_rad, walk.heading_rad), 80);
    const auto r = swing_axis_heading(frames, axes_of(walk));
    ASSERT_TRUE(r);
    EXPECT_EQ(r->cue, AmbiguityCue::ArmSwing);
    EXPECT_LT(error_deg(r->heading_rad, walk.heading_rad), 0.5);
    EXPECT_GT(r->cue_margin, 0.5);
    EXPECT_NEAR(r->eigenvalues(0), 0.8 * 0.8 / 2, 0.01) << "the mean square of the arm's rate";
  }
}

TEST(PcaHeadingTest, SwingAxisNeedsAHorizontalRotation) {
  synthetic::SyntheticWalk walk;
  walk.arm_rate_rad_s = 0.8;
  auto frames = walk.stride(0);
  for (auto& f : frames) f.has_gyro = false;
  EXPECT_FALSE(swing_axis_heading(frames, axes_of(walk))) << "no gyroscope";
  frames = walk.stride(0);
  for (auto& f : frames) f.gyro = Eigen::Vector3d(0, 0, 0.5);  // the phone turns about up only
  EXPECT_FALSE(swing_axis_heading(frames, axes_of(walk))) << "a vertical axis";
  for (auto& f : frames) f.gyro.setZero();
  EXPECT_FALSE(swing_axis_heading(frames, axes_of(walk))) << "no rotation";
  frames = walk.stride(0);
  frames[5].acc.x() = std::nan("");
  EXPECT_FALSE(swing_axis_heading(frames, axes_of(walk))) << "a non-finite acceleration";
}

TEST(PcaHeadingTest, PcaGaRejectsTooFewOrBadFrames) {
  synthetic::SyntheticWalk walk;
  auto frames = walk.stride(0);
  EXPECT_FALSE(pca_ga_heading(std::span(frames).first(2), axes_of(walk), Pose::Holding));
  frames[7].acc.z() = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(pca_ga_heading(frames, axes_of(walk), Pose::Holding));
}
