// Unit tests for core/lowpass_filter.
#include "core/lowpass_filter.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

using namespace pdr;

namespace {

// |H| of a Butterworth low-pass after the pre-warped bilinear transform.
double butterworth_gain(double f_hz, double fc_hz, double fs_hz, int order) {
  const double ratio = std::tan(std::numbers::pi * f_hz / fs_hz) / std::tan(std::numbers::pi * fc_hz / fs_hz);
  return 1 / std::sqrt(1 + std::pow(ratio, 2 * order));
}

// Amplitude of the filter's steady-state response to a unit sine at f_hz.
double measured_gain(double f_hz, double fs_hz) {
  LowpassFilter filter({fs_hz, 15, 4});
  double peak = 0;
  const int n = static_cast<int>(4 * fs_hz);  // 4 s: 1 s of transient, then 3 s measured
  for (int i = 0; i < n; ++i) {
    const double x = std::sin(2 * std::numbers::pi * f_hz * i / fs_hz);
    const double y = filter.update({x, 0, 0}).x();
    if (i > fs_hz) peak = std::max(peak, std::abs(y));
  }
  return peak;
}

}  // namespace

TEST(LowpassFilterTest, GainAt5_15_30HzMatchesButterworthAt100Hz) {
  const LowpassFilter filter({100, 15, 4});
  EXPECT_NEAR(filter.gain_at(5), butterworth_gain(5, 15, 100, 4), 1e-9);
  EXPECT_GT(filter.gain_at(5), 0.9999);
  EXPECT_NEAR(filter.gain_at(15), std::sqrt(0.5), 1e-9);
  EXPECT_NEAR(filter.gain_at(30), 0.0187, 1e-4);  // -34.6 dB
  EXPECT_NEAR(filter.gain_at(0), 1.0, 1e-12);
}

TEST(LowpassFilterTest, GainAt5_15_30HzMatchesButterworthAtTyrex200Hz) {
  const LowpassFilter filter({200, 15, 4});
  EXPECT_NEAR(filter.gain_at(5), butterworth_gain(5, 15, 200, 4), 1e-9);
  EXPECT_GT(filter.gain_at(5), 0.9999);
  EXPECT_NEAR(filter.gain_at(15), std::sqrt(0.5), 1e-9);
  EXPECT_NEAR(filter.gain_at(30), 0.0493, 1e-4);  // -26.1 dB: less pre-warping help at 200 Hz
}

TEST(LowpassFilterTest, FilteredSinesHaveTheDesignedAmplitude) {
  for (double fs : {100.0, 200.0}) {
    const LowpassFilter filter({fs, 15, 4});
    for (double f : {5.0, 15.0, 30.0}) {
      EXPECT_NEAR(measured_gain(f, fs), filter.gain_at(f), 0.01 * filter.gain_at(f) + 1e-4) << f << " Hz at " << fs;
    }
  }
}

TEST(LowpassFilterTest, OddOrderIsButterworthToo) {
  const LowpassFilter filter({100, 15, 3});
  EXPECT_NEAR(filter.gain_at(15), std::sqrt(0.5), 1e-9);
  EXPECT_NEAR(filter.gain_at(30), butterworth_gain(30, 15, 100, 3), 1e-9);
}

TEST(LowpassFilterTest, RampLagsByTheGroupDelay) {
  for (double fs : {100.0, 200.0}) {
    LowpassFilter filter({fs, 15, 4});
    const double delay_s = filter.group_delay_s();
    EXPECT_NEAR(delay_s, fs == 100 ? 0.0256 : 0.0272, 0.0001) << fs;  // the header's figures
    double y = 0, t = 0;
    for (int i = 0; i < static_cast<int>(2 * fs); ++i) {
      t = i / fs;
      y = filter.update({t, 0, 0}).x();
    }
    EXPECT_NEAR(t - y, delay_s, 1e-9) << fs;
  }
}

TEST(LowpassFilterTest, StartsAtRestOnTheFirstSample) {
  LowpassFilter filter({200, 15, 4});
  for (int i = 0; i < 50; ++i) {
    const Eigen::Vector3d y = filter.update({0.1, -0.2, 9.81});
    EXPECT_NEAR((y - Eigen::Vector3d(0.1, -0.2, 9.81)).norm(), 0, 1e-12);
  }
  filter.reset();
  EXPECT_NEAR(filter.update({1, 2, 3}).z(), 3, 1e-12);
}

TEST(LowpassFilterTest, RejectsImpossibleSettings) {
  EXPECT_THROW(LowpassFilter({100, 50, 4}), std::invalid_argument);  // at Nyquist
  EXPECT_THROW(LowpassFilter({100, 0, 4}), std::invalid_argument);
  EXPECT_THROW(LowpassFilter({std::nan(""), 15, 4}), std::invalid_argument);
  EXPECT_THROW(LowpassFilter({100, 15, 0}), std::invalid_argument);
  EXPECT_THROW(LowpassFilter({100, 15, 9}), std::invalid_argument);
}
