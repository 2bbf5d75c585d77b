#include "core/heading_estimator.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "core/angle.hpp"
#include "tests/support/heading_synthetic.hpp"

using namespace pdr;

namespace {

double error_deg(double a, double b) { return std::abs(rad_to_deg(wrap_angle(a - b))); }

HeadingEstimatorSettings with_reference(const synthetic::SyntheticWalk& walk) {
  HeadingEstimatorSettings s;
  const Eigen::Vector3d f = walk.field_enu_ut;
  s.magnetic_reference = {f.norm(), std::asin(-f.z() / f.norm())};
  return s;
}

}  // namespace

// Each pose with its own ambiguity cue in the gyroscope. The synthetic phone keeps its
// orientation while its gyroscope reports the thigh's or arm's rotation, and the attitude
// filter believes the gyroscope: the rotation must return to zero within each stride and stay
// small, or the filter's up tilts (a thigh at 3 and -1 rad/s turns 26 degrees net per stride
// and tilts it by about 20) and the field's dip looks disturbed.
TEST(HeadingEstimatorTest, EveryMethodFindsAStraightWalk) {
  for (Pose pose : {Pose::Holding, Pose::Swinging, Pose::Pocket}) {
    synthetic::SyntheticWalk walk;
    walk.heading_rad = deg_to_rad(30);
    if (pose == Pose::Pocket) {
      walk.thigh_peak_rad_s = 1.2;  // 40% of the stride at 1.2, 60% at -0.8: no net rotation
      walk.thigh_trough_rad_s = -0.8;
    }
    if (pose == Pose::Swinging) walk.arm_rate_rad_s = 0.5;
    HeadingEstimator estimator(with_reference(walk));
    HeadingEstimate e;
    for (int i = 0; i < 10; ++i) e = estimator.update(walk.stride(i * walk.stride_s), pose);
    EXPECT_LT(error_deg(e.heading_rad, walk.heading_rad), 1) << to_string(pose);
    EXPECT_LT(error_deg(e.pca_ga_rad, walk.heading_rad), 1) << to_string(pose);
    EXPECT_LT(error_deg(e.pca_rad, walk.heading_rad), 1) << to_string(pose);
    EXPECT_LT(error_deg(e.offset_rad, walk.heading_rad), 1) << to_string(pose);
    if (pose == Pose::Swinging)
      EXPECT_LT(error_deg(e.swing_axis_rad, walk.heading_rad), 1);
    else
      EXPECT_TRUE(std::isnan(e.swing_axis_rad)) << to_string(pose);
    EXPECT_FALSE(e.magnetically_disturbed);
    EXPECT_GT(e.uncertainty_rad, 0);
    EXPECT_LT(e.uncertainty_rad, walk.heading_rad);
  }
}

TEST(HeadingEstimatorTest, SwingingIsHeadedByTheArmsRotationAxis) {
  // Sideways acceleration larger than the forward one turns PCA-GA's right vector forward (90
  // degrees off); the swing axis is the robust heading's reference and first heading.
  synthetic::SyntheticWalk walk;
  walk.heading_rad = deg_to_rad(30);
  walk.arm_rate_rad_s = 0.5;
  walk.lateral_amplitude = 2.0;
  HeadingEstimator estimator(with_reference(walk));
  HeadingEstimate e;
  for (int i = 0; i < 10; ++i) {
    e = estimator.update(walk.stride(i * walk.stride_s), Pose::Swinging);
    ASSERT_GT(error_deg(e.pca_ga_rad, walk.heading_rad), 80);
    EXPECT_LT(error_deg(e.swing_axis_rad, walk.heading_rad), 1);
    EXPECT_LT(error_deg(e.magnetic_rad, walk.heading_rad), 1);
    EXPECT_LT(error_deg(e.heading_rad, walk.heading_rad), 1);
  }
}

TEST(HeadingEstimatorTest, SwingingWithoutGyroscopeFallsBackToPcaGa) {
  synthetic::SyntheticWalk walk;
  walk.heading_rad = deg_to_rad(30);
  HeadingEstimator estimator(with_reference(walk));
  auto frames = walk.stride(0);
  for (auto& f : frames) f.has_gyro = false;
  const HeadingEstimate e = estimator.update(frames, Pose::Swinging);
  EXPECT_TRUE(std::isnan(e.swing_axis_rad));
  ASSERT_TRUE(std::isfinite(e.pca_ga_rad));
  EXPECT_NEAR(e.magnetic_rad, e.pca_ga_rad, 1e-12);
  EXPECT_TRUE(std::isfinite(e.heading_rad));
}

TEST(HeadingEstimatorTest, GyroCarriesTheHeadingThroughADisturbance) {
  synthetic::SyntheticWalk walk;
  walk.heading_rad = deg_to_rad(-60);
  HeadingEstimator estimator(with_reference(walk));
  double t = 0;
  for (int i = 0; i < 8; ++i, t += walk.stride_s) estimator.update(walk.stride(t), Pose::Holding);

  // A magnet: stronger field, turned 50 degrees in the horizontal.
  synthetic::SyntheticWalk magnet = walk;
  magnet.field_enu_ut = 1.6 * (Eigen::AngleAxisd(deg_to_rad(50), Eigen::Vector3d::UnitZ()) * walk.field_enu_ut);
  double uncertainty = 0;
  for (int i = 0; i < 5; ++i, t += walk.stride_s) {
    const HeadingEstimate e = estimator.update(magnet.stride(t), Pose::Holding);
    EXPECT_TRUE(e.magnetically_disturbed);
    EXPECT_GT(error_deg(e.magnetic_rad, walk.heading_rad), 40);  // the compass is fooled
    // The robust heading hardly: the variance it gives a stride grows with the square of the
    // stride field's departure from the reference.
    EXPECT_LT(error_deg(e.heading_rad, walk.heading_rad), 3 * (i + 1));
    EXPECT_GT(e.uncertainty_rad, uncertainty);  // and it grows less certain
    uncertainty = e.uncertainty_rad;
  }
  HeadingEstimate clean = estimator.update(walk.stride(t), Pose::Holding);
  EXPECT_FALSE(clean.magnetically_disturbed);
  EXPECT_LT(clean.uncertainty_rad, uncertainty);
  for (int i = 0; i < 3; ++i) clean = estimator.update(walk.stride(t += walk.stride_s), Pose::Holding);
  EXPECT_LT(error_deg(clean.heading_rad, walk.heading_rad), 1);  // pulled back to magnetic
}

// A pocket walk whose ambiguity cue turns against it (the phone sits otherwise in the pocket,
// or the gait changes): PCA-GA's vote follows the cue and points back the way the walker came,
// but the gyroscope says the walker never turned, and the offset keeps the true heading.
TEST(HeadingEstimatorTest, TheGyroscopeOverrulesAnAmbiguityFlipThatNeverTurned) {
  const auto final_errors_deg = [](double flip_max_sigma_rad) {
    synthetic::SyntheticWalk walk;
    walk.heading_rad = deg_to_rad(30);
    walk.thigh_peak_rad_s = 1.2;
    walk.thigh_trough_rad_s = -0.8;
    HeadingEstimatorSettings settings = with_reference(walk);
    settings.reference_flip_max_sigma_rad = flip_max_sigma_rad;
    HeadingEstimator estimator(settings);
    double t = 0;
    for (int i = 0; i < 20; ++i, t += walk.stride_s) estimator.update(walk.stride(t), Pose::Pocket);
    synthetic::SyntheticWalk flipped = walk;  // the cue's trough now beats its peak
    flipped.thigh_peak_rad_s = 0.8;
    flipped.thigh_trough_rad_s = -1.2;
    HeadingEstimate e;
    for (int i = 0; i < 200; ++i, t += walk.stride_s) e = estimator.update(flipped.stride(t), Pose::Pocket);
    return std::pair{error_deg(e.pca_ga_rad, walk.heading_rad), error_deg(e.heading_rad, walk.heading_rad)};
  };
  const auto [pca_ga_deg, heading_deg] =
      final_errors_deg(kDefaultHeadingEstimatorSettings.reference_flip_max_sigma_rad);
  EXPECT_GT(pca_ga_deg, 170);  // the vote has turned
  EXPECT_LT(heading_deg, 5);
  const auto [unchecked_pca_ga_deg, unchecked_heading_deg] = final_errors_deg(0);  // no check: it turns too
  EXPECT_GT(unchecked_pca_ga_deg, 170);
  EXPECT_GT(unchecked_heading_deg, 90);
}

// The pipeline gives no reference: the estimator learns it from the walk's own strides.
TEST(HeadingEstimatorTest, LearnsTheUndisturbedFieldFromTheWalk) {
  synthetic::SyntheticWalk walk;
  synthetic::SyntheticWalk magnet = walk;
  magnet.field_enu_ut = 1.6 * walk.field_enu_ut;
  HeadingEstimator estimator;
  double t = 0;
  const std::size_t learning = kDefaultMagneticReferenceTrackerSettings.min_strides;
  for (std::size_t i = 0; i < learning; ++i, t += walk.stride_s) {
    // Until it has seen enough strides nothing is flagged, not even a magnet.
    EXPECT_FALSE(estimator.update((i == 3 ? magnet : walk).stride(t), Pose::Holding).magnetically_disturbed);
  }
  EXPECT_FALSE(estimator.update(walk.stride(t), Pose::Holding).magnetically_disturbed);
  const HeadingEstimate e = estimator.update(magnet.stride(t += walk.stride_s), Pose::Holding);
  EXPECT_TRUE(e.magnetically_disturbed);
  EXPECT_NEAR(e.disturbance.field_deviation_ut, 0.6 * walk.field_enu_ut.norm(), 1.0);
  estimator.forget_magnetic_reference();
  EXPECT_FALSE(estimator.update(magnet.stride(t += walk.stride_s), Pose::Holding).magnetically_disturbed);
}

TEST(HeadingEstimatorTest, DeclinationTurnsMagneticIntoTrueNorth) {
  synthetic::SyntheticWalk walk;
  HeadingEstimatorSettings settings = with_reference(walk);
  settings.declination_rad = deg_to_rad(2.5);
  HeadingEstimator estimator(settings);
  const HeadingEstimate e = estimator.update(walk.stride(0), Pose::Holding);
  EXPECT_NEAR(rad_to_deg(e.heading_rad), 2.5, 0.5);
  EXPECT_NEAR(rad_to_deg(e.pca_ga_rad), 2.5, 0.5);
}

TEST(HeadingEstimatorTest, HostileInputGivesNoHeadingAndNoCrash) {
  HeadingEstimator estimator;
  EXPECT_TRUE(std::isnan(estimator.update({}, Pose::Holding).heading_rad));
  synthetic::SyntheticWalk walk;
  auto frames = walk.stride(0);
  for (auto& f : frames) f.acc.x() = std::nan("");
  EXPECT_TRUE(std::isnan(estimator.update(frames, Pose::Pocket).heading_rad));
  frames = walk.stride(10);
  for (auto& f : frames) f.has_mag = false;
  EXPECT_TRUE(std::isnan(estimator.update(frames, Pose::Swinging).pca_ga_rad));
  // Time going backwards and a stride far longer than the buffer are tolerated.
  walk.stride_s = 20;
  const HeadingEstimate e = estimator.update(walk.stride(0), Pose::Holding);
  EXPECT_TRUE(std::isfinite(e.heading_rad));
}
