// HardIronRefiner on synthetic walks: the Earth field (45 microtesla, dip 60 degrees) seen by a
// phone that turns about the vertical, plus the offset its calibration left over.
#include "core/hard_iron_refiner.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>

using namespace pdr;

namespace {

constexpr double kField_ut = 45;
constexpr double kDip_rad = 60 * std::numbers::pi / 180;
constexpr double kRate_hz = 100;

// The field in the axes of a phone held flat (z up) facing `heading_rad`, with noise.
Eigen::Vector3d flat_phone_reading(double heading_rad, std::mt19937& random) {
  std::normal_distribution<double> noise(0, 0.5);
  const double horizontal = kField_ut * std::cos(kDip_rad);
  return {horizontal * std::cos(heading_rad) + noise(random), -horizontal * std::sin(heading_rad) + noise(random),
          -kField_ut * std::sin(kDip_rad) + noise(random)};
}

// A walk turning at `turn_rad_s` for `duration_s`, readings with `left_over` added.
void walk(HardIronRefiner& refiner, const Eigen::Vector3d& left_over, double turn_rad_s, double duration_s,
          std::mt19937& random) {
  for (int k = 0; k < duration_s * kRate_hz; ++k) {
    refiner.update(flat_phone_reading(turn_rad_s * k / kRate_hz, random) + left_over);
  }
}

}  // namespace

TEST(HardIronRefinerTest, AFlatPhoneTurningFindsTheHorizontalOffsetLeftOver) {
  std::mt19937 random(1);
  HardIronRefiner refiner;
  refiner.reset(47);  // the calibration session's field, 2 microtesla off this room's
  const Eigen::Vector3d left_over(3, -18, 0);
  walk(refiner, left_over, 0.4, 60, random);  // a turn every 16 s
  EXPECT_GT(refiner.diagnostics().accepted_fits, 0u);
  EXPECT_NEAR(refiner.offset_ut().x(), left_over.x(), 0.5);
  EXPECT_NEAR(refiner.offset_ut().y(), left_over.y(), 0.5);
  // The vertical is not pinned by a flat phone: it leans on the expected field instead.
  EXPECT_NEAR(refiner.offset_ut().z(), left_over.z(), 3);
  const Eigen::Vector3d refined = refiner.apply(flat_phone_reading(1.0, random) + left_over);
  EXPECT_NEAR(std::atan2(-refined.y(), refined.x()), 1.0, 0.03);  // the heading is right again
}

TEST(HardIronRefinerTest, APhoneThatNeverTurnsIsLeftAsCalibrated) {
  std::mt19937 random(2);
  HardIronRefiner refiner;
  refiner.reset(45);
  walk(refiner, {3, -18, 0}, 0.0, 60, random);
  EXPECT_GT(refiner.diagnostics().fits, 0u);
  EXPECT_EQ(refiner.diagnostics().accepted_fits, 0u);
  EXPECT_EQ(refiner.offset_ut(), Eigen::Vector3d::Zero());
}

TEST(HardIronRefinerTest, AMagnetWalkedPastIsLeftOutOnceTheOffsetIsKnown) {
  std::mt19937 random(3);
  HardIronRefiner refiner;
  refiner.reset(45);
  const Eigen::Vector3d left_over(-6, 10, 0);
  walk(refiner, left_over, 0.4, 60, random);
  const Eigen::Vector3d before = refiner.offset_ut();
  const auto left_out_before = refiner.diagnostics().left_out;
  for (int k = 0; k < 5 * kRate_hz; ++k) {  // 5 s next to a magnet: the field triples
    refiner.update(3 * flat_phone_reading(0.4 * k / kRate_hz, random) + left_over);
  }
  EXPECT_EQ(refiner.diagnostics().left_out, left_out_before + 500);
  walk(refiner, left_over, 0.4, 10, random);
  EXPECT_LT((refiner.offset_ut() - before).norm(), 0.5);
}

TEST(HardIronRefinerTest, NonFiniteReadingsAreLeftOutAndBadSettingsRefused) {
  HardIronRefiner refiner;
  refiner.update({std::numeric_limits<double>::quiet_NaN(), 0, 0});
  refiner.update({std::numeric_limits<double>::infinity(), 0, 0});
  EXPECT_EQ(refiner.diagnostics().readings, 2u);
  EXPECT_EQ(refiner.diagnostics().left_out, 2u);
  EXPECT_EQ(refiner.apply({1, 2, 3}), Eigen::Vector3d(1, 2, 3));
  HardIronRefinerSettings bad;
  bad.memory_readings = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(HardIronRefiner{bad}, std::invalid_argument);
  bad = {};
  bad.max_field_ut = bad.min_field_ut;
  EXPECT_THROW(HardIronRefiner{bad}, std::invalid_argument);
}
