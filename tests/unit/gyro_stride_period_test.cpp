// Unit tests for core/gyro_stride_period: rotation rates with known periods, at rest, and
// without any period.
#include "core/gyro_stride_period.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <random>
#include <stdexcept>

using pdr::GyroStridePeriod;
using pdr::GyroStridePeriodSettings;

namespace {

constexpr double kRate = 100;
constexpr double kPi = 3.14159265358979323846;

// `seconds` of a rotation about the device z axis with the given shape, plus white noise on
// all three axes.
template <class Shape>
void feed(GyroStridePeriod& estimator, double seconds, Shape shape, double noise_rad_s, unsigned seed = 1) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> gauss(0, noise_rad_s);
  for (int i = 0; i < static_cast<int>(seconds * kRate); ++i) {
    const double t = i / kRate;
    estimator.update({gauss(rng), gauss(rng), shape(t) + gauss(rng)});
  }
}

// The period a fresh estimator measures after 6 s of `shape`.
template <class Shape>
std::optional<double> period_after_6_s(Shape shape, double noise_rad_s, unsigned seed = 1) {
  GyroStridePeriod estimator;
  feed(estimator, 6, shape, noise_rad_s, seed);
  return estimator.period_s();
}

}  // namespace

TEST(GyroStridePeriodTest, MeasuresTheStrideOfASwingingArm) {
  for (double period_s : {1.0, 1.5, 1.9}) {
    const auto measured = period_after_6_s([&](double t) { return 2 * std::sin(2 * kPi * t / period_s); }, 0.2);
    ASSERT_TRUE(measured) << period_s;
    EXPECT_NEAR(*measured, period_s, 0.03);
  }
}

TEST(GyroStridePeriodTest, TakesTheStrideNotItsHarmonicNorItsMultiple) {
  // A slow swing with a strong second harmonic (the arm's stop at each end): half the stride,
  // 0.9 s, lies in the range but does not repeat the swing.
  const auto slow = period_after_6_s(
      [](double t) { return 2 * std::sin(2 * kPi * t / 1.8) + 1.2 * std::sin(4 * kPi * t / 1.8); }, 0.1);
  ASSERT_TRUE(slow);
  EXPECT_NEAR(*slow, 1.8, 0.03);
  // A quick swing: two strides, 2.2 s, correlate as well as one, but one comes first.
  const auto quick = period_after_6_s([](double t) { return 2 * std::sin(2 * kPi * t / 1.1); }, 0.1);
  ASSERT_TRUE(quick);
  EXPECT_NEAR(*quick, 1.1, 0.03);
}

TEST(GyroStridePeriodTest, ARunsStrideIsBelowTheRangeAndItsMultipleIsNotTakenForOne) {
  EXPECT_FALSE(period_after_6_s([](double t) { return 4 * std::sin(2 * kPi * t / 0.7); }, 0.2));  // not 1.4 s
  // A thigh's sharp turn every 0.7 s: its lobe is too narrow to reach the range, but 1.4 s
  // correlates as well as 0.7 s.
  EXPECT_FALSE(period_after_6_s(
      [](double t) { return 4 * std::exp(-0.5 * std::pow((std::fmod(t, 0.7) - 0.35) / 0.04, 2)); }, 0.2));
  // Just inside the range, a stride's lobe begins below it.
  const auto brisk = period_after_6_s([](double t) { return 2 * std::sin(2 * kPi * t / 0.86); }, 0.1);
  ASSERT_TRUE(brisk);
  EXPECT_NEAR(*brisk, 0.86, 0.03);
}

TEST(GyroStridePeriodTest, APhoneAtRestOrTurnedAtRandomHasNoStride) {
  EXPECT_FALSE(period_after_6_s([](double) { return 0.0; }, 0.05));
  EXPECT_FALSE(period_after_6_s([](double) { return 0.0; }, 1.0, 7));
}

TEST(GyroStridePeriodTest, NeedsAWindowAndItsLongestLagSinceTheLastResetOrNonFiniteSample) {
  GyroStridePeriod estimator;
  const auto swing = [](double t) { return 2 * std::sin(2 * kPi * t / 1.5); };
  feed(estimator, 4.3, swing, 0.0);  // 2 s window + 2.4 s longest lag not reached yet
  EXPECT_FALSE(estimator.period_s());
  feed(estimator, 0.2, swing, 0.0);
  EXPECT_TRUE(estimator.period_s());
  estimator.reset();
  feed(estimator, 1, swing, 0.0);
  EXPECT_FALSE(estimator.period_s());
  // A non-finite sample restarts it too.
  feed(estimator, 5, swing, 0.0);
  ASSERT_TRUE(estimator.period_s());
  estimator.update({0, std::nan(""), 0});
  EXPECT_FALSE(estimator.period_s());
  feed(estimator, 4.5, swing, 0.0);
  ASSERT_TRUE(estimator.period_s());
  EXPECT_NEAR(*estimator.period_s(), 1.5, 0.02);
}

TEST(GyroStridePeriodTest, RejectsSettingsThatCannotWork) {
  GyroStridePeriodSettings s;
  s.sample_rate_hz = 0;
  EXPECT_THROW(GyroStridePeriod{s}, std::invalid_argument);
  s = {};
  s.min_period_s = s.max_period_s;
  EXPECT_THROW(GyroStridePeriod{s}, std::invalid_argument);
  s = {};
  s.max_period_s = 4;  // 2 s window + 4 s lag exceed the history at 100 Hz
  EXPECT_THROW(GyroStridePeriod{s}, std::invalid_argument);
  s = {};
  s.min_correlation = std::nan("");
  EXPECT_THROW(GyroStridePeriod{s}, std::invalid_argument);
}
