// core/magnetometer_calibration on tyrex-attitude's calibration recordings.
#include "core/magnetometer_calibration.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "clients/io/datasets.hpp"
#include "clients/io/load_recording.hpp"
#include "tests/support/calibrated_readings.hpp"

using namespace pdr;
using pdr::test::calibrated;

TEST(MagCalibrationDatasetTest, TyrexCalibrationRecordingsReachAtMost1Point5PercentCv) {
  const auto root = io::datasets_dir();
  if (!root) GTEST_SKIP() << "datasets folder absent (set PDR_DATASETS or put it at ../shared/datasets)";
  for (int i = 1; i <= 4; ++i) {
    const std::string name = "calib_mag_Nexus5_d" + std::to_string(i);
    const Recording r = io::load_recording(*root / "tyrex-attitude" / name);
    std::vector<Eigen::Vector3d> raw, android;
    ASSERT_EQ(r.magnetometer_bias.size(), r.magnetometer.size()) << name;
    for (std::size_t k = 0; k < r.magnetometer.size(); ++k) {
      raw.push_back(r.magnetometer[k].value);
      android.push_back(r.magnetometer[k].value - r.magnetometer_bias[k].value);
    }
    const MagCalibration c = fit_mag_calibration(raw);
    EXPECT_EQ(c.model, MagModel::Ellipsoid) << name;
    EXPECT_GT(c.field_ut, 40) << name;  // about 47 uT in that room
    EXPECT_LT(c.field_ut, 55) << name;
    const double cv = magnitude_cv(calibrated(c, raw));
    EXPECT_LE(cv, 0.015) << name;
    EXPECT_GT(magnitude_cv(android), 2 * cv) << name;  // Android's m - b: 3-5%
  }
}
