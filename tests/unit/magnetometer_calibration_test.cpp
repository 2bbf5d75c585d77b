// Unit tests for core/magnetometer_calibration and its JSON form.
#include "core/magnetometer_calibration.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

#include "protocol/magnetometer_calibration_json.hpp"
#include "tests/support/calibrated_readings.hpp"

using namespace pdr;
using pdr::test::calibrated;

namespace {

constexpr double kField_ut = 48;

// A distorted magnetometer: raw = A h + b + noise, with |h| = kField_ut.
struct Distortion {
  Eigen::Matrix3d a;
  Eigen::Vector3d b;
  double noise_ut;
};

Distortion phone_like() {
  Distortion d;
  d.a << 1.06, 0.04, -0.03,  //
      0.01, 0.95, 0.05,      // not symmetric: includes a rotation, which no
      -0.02, 0.03, 1.02;     // magnitude-based fit can (or needs to) recover
  d.b = {35, -70, 410};
  d.noise_ut = 0.3;
  return d;
}

// Directions within max_angle_rad of +z (pi: the whole sphere), uniform in area.
std::vector<Eigen::Vector3d> readings(const Distortion& d, std::size_t n, double max_angle_rad, unsigned seed = 3) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::normal_distribution<double> noise(0, d.noise_ut);
  std::vector<Eigen::Vector3d> out;
  for (std::size_t i = 0; i < n; ++i) {
    const double z = 1 - u(rng) * (1 - std::cos(max_angle_rad));
    const double phi = 2 * std::numbers::pi * u(rng);
    const double r = std::sqrt(1 - z * z);
    const Eigen::Vector3d h = kField_ut * Eigen::Vector3d(r * std::cos(phi), r * std::sin(phi), z);
    out.push_back(d.a * h + d.b + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
  }
  return out;
}

}  // namespace

TEST(MagCalibrationTest, EllipsoidRecoversASyntheticDistortionWithin1Percent) {
  const Distortion d = phone_like();
  const auto raw = readings(d, 2000, std::numbers::pi);
  const MagCalibration c = fit_mag_calibration(raw);
  ASSERT_EQ(c.model, MagModel::Ellipsoid) << to_string(c.ellipsoid_issue);
  EXPECT_EQ(c.ellipsoid_issue, MagFitIssue::None);
  EXPECT_LT((c.offset_ut - d.b).norm(), 0.01 * kField_ut);
  // With a determinant-1 soft iron the field comes out as |h| det(A)^(1/3).
  const double expected_field = kField_ut * std::cbrt(d.a.determinant());
  EXPECT_NEAR(c.field_ut, expected_field, 0.01 * expected_field);
  EXPECT_NEAR(c.soft_iron.determinant(), 1, 1e-9);
  EXPECT_LT((c.soft_iron - c.soft_iron.transpose()).norm(), 1e-12);
  // soft_iron * A maps the true field to the calibrated one: a rotation times a scale.
  const Eigen::Matrix3d wa = c.soft_iron * d.a * (kField_ut / c.field_ut);
  EXPECT_LT((wa.transpose() * wa - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 0.01);
  // What is left is the noise: 0.3 uT on 48 uT.
  EXPECT_LT(magnitude_cv(calibrated(c, raw)), 0.0075);
  EXPECT_GT(magnitude_cv(raw), 0.05);  // only the offset and matrix, not the data, were easy
  EXPECT_GT(c.coverage, 0.95);
  EXPECT_NEAR(c.residual, magnitude_cv(calibrated(c, raw)), 0.001);
}

TEST(MagCalibrationTest, PoorCoverageFallsBackToTheSphere) {
  Distortion d = phone_like();
  d.a = Eigen::Matrix3d::Identity();                                // hard iron only: a sphere describes it exactly
  const auto raw = readings(d, 1500, 60 * std::numbers::pi / 180);  // a 60 degree cap: 25% of the sphere
  const MagCalibration c = fit_mag_calibration(raw);
  ASSERT_EQ(c.model, MagModel::Sphere);
  EXPECT_EQ(c.ellipsoid_issue, MagFitIssue::PoorCoverage);
  EXPECT_EQ(c.sphere_issue, MagFitIssue::None);
  EXPECT_GT(c.coverage, 0.2);
  EXPECT_LT(c.coverage, kDefaultMagCalibrationSettings.min_ellipsoid_coverage);
  EXPECT_LT((c.offset_ut - d.b).norm(), 0.02 * kField_ut);
  EXPECT_NEAR(c.field_ut, kField_ut, 0.01 * kField_ut);
  EXPECT_EQ(c.soft_iron, Eigen::Matrix3d::Identity() * c.soft_iron(0, 0));
  EXPECT_NEAR(c.soft_iron(0, 0), 1, 1e-12);
}

TEST(MagCalibrationTest, APhoneThatBarelyTurnsGetsNoCalibration) {
  const auto raw = readings(phone_like(), 500, 15 * std::numbers::pi / 180);
  const MagCalibration c = fit_mag_calibration(raw);
  EXPECT_EQ(c.model, MagModel::None);
  EXPECT_EQ(c.sphere_issue, MagFitIssue::PoorCoverage);
  EXPECT_NE(c.ellipsoid_issue, MagFitIssue::None);
  EXPECT_EQ(apply(c, raw[0]), raw[0]);
}

TEST(MagCalibrationTest, AFieldNoPlanetHasIsRejected) {
  Distortion d = phone_like();
  d.a *= 3;  // 144 uT: next to a magnet, not the Earth's field
  const MagCalibration c = fit_mag_calibration(readings(d, 1000, std::numbers::pi));
  EXPECT_EQ(c.model, MagModel::None);
  EXPECT_EQ(c.ellipsoid_issue, MagFitIssue::FieldOutOfRange);
  EXPECT_EQ(c.sphere_issue, MagFitIssue::FieldOutOfRange);
}

TEST(MagCalibrationTest, ADisturbedSessionFailsTheResidualGate) {
  Distortion d = phone_like();
  d.noise_ut = 3;  // 6% of the field: a steel building, not sensor noise
  const MagCalibration c = fit_mag_calibration(readings(d, 1000, std::numbers::pi));
  EXPECT_EQ(c.model, MagModel::None);
  EXPECT_EQ(c.ellipsoid_issue, MagFitIssue::ResidualTooLarge);
  EXPECT_EQ(c.sphere_issue, MagFitIssue::ResidualTooLarge);
}

TEST(MagCalibrationTest, NonFiniteReadingsAreIgnoredAndFewReadingsRefused) {
  auto raw = readings(phone_like(), 600, std::numbers::pi);
  const MagCalibration clean = fit_mag_calibration(raw);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  raw.insert(raw.begin() + 10, Eigen::Vector3d(nan, 0, 0));
  raw.push_back(Eigen::Vector3d(0, std::numeric_limits<double>::infinity(), 0));
  raw.push_back(Eigen::Vector3d(1e300, 0, 0));
  const MagCalibration dirty = fit_mag_calibration(raw);
  EXPECT_EQ(dirty.samples, 600u);
  EXPECT_LT((dirty.offset_ut - clean.offset_ut).norm(), 1e-9);

  const std::vector<Eigen::Vector3d> few(raw.begin(), raw.begin() + 20);
  const MagCalibration none = fit_mag_calibration(few);
  EXPECT_EQ(none.model, MagModel::None);
  EXPECT_EQ(none.ellipsoid_issue, MagFitIssue::TooFewSamples);
  EXPECT_EQ(fit_mag_calibration({}).model, MagModel::None);
}

TEST(MagCalibrationTest, CoverageCountsDirectionCells) {
  const std::vector<Eigen::Vector3d> six = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  EXPECT_NEAR(direction_coverage(six, Eigen::Vector3d::Zero(), 100), 0.06, 1e-12);
  const auto raw = readings(phone_like(), 5000, std::numbers::pi);
  EXPECT_EQ(direction_coverage(raw, phone_like().b, 100), 1.0);
  EXPECT_LT(direction_coverage(raw, Eigen::Vector3d::Zero(), 100), 0.05);  // seen from far away
}

TEST(MagCalibrationTest, OnlineCalibratorConvergesFromAStreamWithBoundedMemory) {
  const Distortion d = phone_like();
  OnlineMagCalibrator online;
  // The phone first lies still for 10 s (no calibration possible), then turns everywhere.
  const auto still = readings(d, 500, 0.05, 11);
  const auto turning = readings(d, 4000, std::numbers::pi, 12);
  for (const auto& m : still) EXPECT_FALSE(online.update(m));
  EXPECT_EQ(online.calibration().model, MagModel::None);
  std::size_t accepted_updates = 0;
  for (const auto& m : turning) accepted_updates += online.update(m);
  online.update(Eigen::Vector3d(std::nan(""), 0, 0));
  const auto diag = online.diagnostics();
  EXPECT_GE(accepted_updates, 1u);
  EXPECT_EQ(diag.rejected, 1u);
  EXPECT_LE(diag.filled_cells, 100u);
  const MagCalibration& c = online.calibration();
  ASSERT_EQ(c.model, MagModel::Ellipsoid);
  EXPECT_LT((c.offset_ut - d.b).norm(), 0.01 * kField_ut);
  EXPECT_LT(magnitude_cv(calibrated(c, turning)), 0.009);
}

TEST(MagCalibrationTest, JsonRoundTripsAndRejectsHostileInput) {
  const MagCalibration c = fit_mag_calibration(readings(phone_like(), 800, std::numbers::pi));
  const nlohmann::json j = c;
  const auto back = j.get<MagCalibration>();
  EXPECT_EQ(back.model, c.model);
  EXPECT_EQ(back.offset_ut, c.offset_ut);
  EXPECT_EQ(back.soft_iron, c.soft_iron);
  EXPECT_EQ(back.field_ut, c.field_ut);
  EXPECT_EQ(back.samples, c.samples);

  const auto rejects = [&](const std::function<void(nlohmann::json&)>& spoil) {
    nlohmann::json bad = j;
    spoil(bad);
    EXPECT_THROW(bad.get<MagCalibration>(), std::invalid_argument) << bad.dump();
  };
  rejects([](nlohmann::json& b) { b.erase("offset_ut"); });
  rejects([](nlohmann::json& b) { b["model"] = "cube"; });
  rejects([](nlohmann::json& b) { b["model"] = 3; });
  rejects([](nlohmann::json& b) { b["offset_ut"] = {1, 2}; });
  rejects([](nlohmann::json& b) { b["offset_ut"] = {1, "2", 3}; });
  rejects([](nlohmann::json& b) { b["offset_ut"] = {1e9, 0, 0}; });
  rejects([](nlohmann::json& b) { b["soft_iron"] = {{1, 0, 0}, {0, 1, 0}, {0, 0, -1}}; });  // a mirror
  rejects([](nlohmann::json& b) { b["soft_iron"] = {{1, 0, 0}, {0, 1, 0}}; });
  rejects([](nlohmann::json& b) { b["samples"] = -4; });
  rejects([](nlohmann::json& b) { b = nlohmann::json::array(); });
  // Beyond physics, or not a member of the format at all.
  rejects([](nlohmann::json& b) { b["soft_iron"] = {{1e300, 0, 0}, {0, 1, 0}, {0, 0, 1}}; });
  rejects([](nlohmann::json& b) { b["soft_iron"] = {{1e-3, 0, 0}, {0, 1, 0}, {0, 0, 1}}; });  // squashes space
  rejects([](nlohmann::json& b) { b["field_ut"] = 1e6; });
  rejects([](nlohmann::json& b) { b["coverage"] = 2; });
  rejects([](nlohmann::json& b) { b["residual"] = -1; });
  rejects([](nlohmann::json& b) { b["offset"] = {0, 0, 0}; });
  // The optional fields may be left out.
  const auto minimal =
      nlohmann::json{{"model", "sphere"}, {"offset_ut", {1, 2, 3}}, {"soft_iron", {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}}}
          .get<MagCalibration>();
  EXPECT_EQ(apply(minimal, Eigen::Vector3d(1, 2, 4)), Eigen::Vector3d(0, 0, 1));
}
