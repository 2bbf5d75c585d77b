#include "core/mode_features.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

using namespace pdr;

namespace {

double feature(const ModeFeatureVector& f, const char* name) { return f[*mode_feature_index(name)]; }

// Phone lying flat (gravity on +z) with a sinusoid of `amplitude` m/s^2 at `hz` on z and a
// rotation rate sinusoid about x.
std::vector<ImuFrame> sine_window(double hz, double amplitude, bool gyro = true) {
  std::vector<ImuFrame> w(kModeWindowFrames);
  for (std::size_t n = 0; n < w.size(); ++n) {
    const double t = double(n) / kModeSampleRateHz;
    w[n].t_s = t;
    w[n].acc = {0, 0, 9.81 + amplitude * std::sin(2 * std::numbers::pi * hz * t)};
    w[n].gyro = {0.5 * std::sin(2 * std::numbers::pi * hz / 2 * t), 0, 0};
    w[n].has_gyro = gyro;
  }
  return w;
}

}  // namespace

TEST(ModeFeaturesTest, NamesAreUniqueAndIndexed) {
  const auto table = mode_feature_table();
  for (std::size_t i = 0; i < table.size(); ++i) EXPECT_EQ(mode_feature_index(table[i].name), i) << table[i].name;
  EXPECT_FALSE(mode_feature_index("no_such_feature").has_value());
}

TEST(ModeFeaturesTest, SineGivesKnownStatisticsAndSpectrum) {
  // 2 Hz is not on a bin (bins are 0.39 Hz apart): the interpolated peak must still land close.
  const auto f = compute_mode_features(sine_window(2.0, 1.0));
  EXPECT_NEAR(feature(f, "acc_z_mean"), 9.81, 0.01);
  EXPECT_NEAR(feature(f, "acc_z_log_var"), std::log10(0.5), 0.02);  // A^2 / 2
  EXPECT_NEAR(feature(f, "acc_x_log_var"), -6, 1e-9);               // the floor
  EXPECT_NEAR(feature(f, "acc_z_dominant_hz"), 2.0, 0.1);
  EXPECT_NEAR(feature(f, "acc_z_log_band_1.5_2.5"), std::log10(0.5), 0.05);  // all power in the step band
  EXPECT_LT(feature(f, "acc_z_log_band_4_10"), -3);
  EXPECT_NEAR(feature(f, "gyro_x_dominant_hz"), 1.0, 0.1);
  EXPECT_NEAR(feature(f, "gyro_total_log_var"), std::log10(0.125), 0.04);  // 2.56 periods: not exactly A^2/2
  EXPECT_NEAR(feature(f, "gravity_z_cos"), 1.0, 1e-3);
  EXPECT_NEAR(feature(f, "gravity_x_abs_cos"), 0.0, 1e-6);
}

TEST(ModeFeaturesTest, PoseGeometryOfAKnownMotion) {
  // Bounce along gravity at 2 Hz, rotation about device x (horizontal) at 1 Hz: a thigh-like
  // swing once per stride over a body bouncing once per step.
  const auto f = compute_mode_features(sine_window(2.0, 1.0));
  EXPECT_NEAR(feature(f, "gravity_z_abs_cos"), 1.0, 1e-3);
  EXPECT_NEAR(feature(f, "gravity_y_abs_cos"), 0.0, 1e-9);
  EXPECT_NEAR(feature(f, "gravity_log_spread"), -6, 0.01);  // the direction never changes: the floor
  EXPECT_NEAR(feature(f, "acc_vertical_share"), 1.0, 1e-6);
  EXPECT_NEAR(feature(f, "gyro_vertical_share"), 0.0, 1e-9);
  EXPECT_NEAR(feature(f, "gyro_x_share"), 1.0, 1e-6);
  EXPECT_NEAR(feature(f, "gyro_z_share"), 0.0, 1e-9);
  EXPECT_NEAR(feature(f, "gyro_stride_ratio"), 0.5, 0.05);
}

TEST(ModeFeaturesTest, TiltRatePowerCountsRotationAboutTheHorizontalNotAboutTheVertical) {
  // Flat phone (gravity on z): 0.5 rad/s about x is all tilt; the mean of its square over the
  // window is 0.5^2 / 2 up to the 2.56 periods the window holds, as for gyro_total_log_var.
  auto w = sine_window(2.0, 1.0);
  const auto tilting = compute_mode_features(w);
  EXPECT_NEAR(feature(tilting, "gyro_tilt_log_power"), std::log10(0.125), 0.04);
  // The same rotation about z (the vertical: the walker turning) is no tilt at all: the floor.
  for (auto& frame : w) frame.gyro = {0, 0, frame.gyro.x()};
  const auto turning = compute_mode_features(w);
  EXPECT_NEAR(feature(turning, "gyro_tilt_log_power"), -6, 0.01);
  EXPECT_NEAR(feature(turning, "gyro_total_log_var"), feature(tilting, "gyro_total_log_var"), 1e-9);
}

TEST(ModeFeaturesTest, PoseGeometryIgnoresWhichWayUpThePhoneIs) {
  // Turned 180 degrees about y (upside down in the pocket, or the other ear): x and z flip sign.
  auto w = sine_window(2.0, 1.0);
  const auto upright = compute_mode_features(w);
  for (auto& frame : w) {
    frame.acc = {-frame.acc.x(), frame.acc.y(), -frame.acc.z()};
    frame.gyro = {-frame.gyro.x(), frame.gyro.y(), -frame.gyro.z()};
  }
  const auto turned = compute_mode_features(w);
  const auto table = mode_feature_table();
  for (std::size_t i = kModeFeatureCount - kModeGeometryFeatureCount; i < kModeFeatureCount; ++i) {
    EXPECT_NEAR(turned[i], upright[i], 1e-9) << table[i].name;
  }
  EXPECT_NEAR(feature(turned, "gravity_z_cos"), -1.0, 1e-3);  // the signed cosine does see it
}

TEST(ModeFeaturesTest, WithoutGyroTheGyroFeaturesAreZero) {
  const auto f = compute_mode_features(sine_window(2.0, 1.0, false));
  const auto table = mode_feature_table();
  for (std::size_t i = 0; i < table.size(); ++i) {
    if (table[i].needs_gyro) {
      EXPECT_EQ(f[i], 0.0) << table[i].name;
    }
  }
  EXPECT_NEAR(feature(f, "acc_z_dominant_hz"), 2.0, 0.1);
}

TEST(ModeFeaturesTest, RejectsWrongLengthAndFlagsNonFinite) {
  auto w = sine_window(2.0, 1.0);
  EXPECT_THROW(compute_mode_features(std::span(w.data(), w.size() - 1)), std::invalid_argument);
  w[10].acc.x() = std::nan("");
  EXPECT_FALSE(mode_features_finite(compute_mode_features(w)));
}
