// `pdr magcal --json` prints a user calibration that the daemon's PUT and `pdr run
// --calibration` take as it is.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "clients/io/datasets.hpp"
#include "clients/pdr/commands.hpp"
#include "core/pipeline.hpp"
#include "protocol/user_calibration_json.hpp"
#include "tests/support/capture_stdout.hpp"

TEST(CmdMagcalDatasetTest, JsonIsAUserCalibrationThePipelineTakesAsPrinted) {
  const auto datasets = pdr::io::datasets_dir();
  if (!datasets) GTEST_SKIP() << "shared datasets not found (set PDR_DATASETS or see README)";
  std::string out;
  {
    pdr::test::CaptureStdout capture;
    ASSERT_EQ(pdr::cli::cmd_magcal({(*datasets / "tyrex-attitude/calib_mag_Nexus5_d1").string(), "--json"}), 0);
    out = capture.text();
  }
  const auto printed = nlohmann::json::parse(out);
  pdr::Pipeline pipeline;
  pdr::UserCalibration parsed;
  ASSERT_NO_THROW(parsed = pdr::protocol::parse_user_calibration(printed));  // the PUT validates with exactly this
  pipeline.apply_calibration(parsed);
  ASSERT_TRUE(pipeline.calibration().magnetometer);
  EXPECT_EQ(pipeline.calibration().magnetometer->model, pdr::MagModel::Ellipsoid);
  EXPECT_NEAR(pipeline.calibration().magnetometer->offset_ut.z(), 410, 5);
  const auto fitted_from = nlohmann::json::parse(pipeline.calibration().fitted_from_json);
  EXPECT_EQ(fitted_from["name"], "calib_mag_Nexus5_d1");
  EXPECT_LT(fitted_from["magnitude_cv"]["calibrated"].get<double>(), 0.015);
  // Kept as given, and still refused when it is not an object.
  EXPECT_EQ(pdr::protocol::to_json(pipeline.calibration())["fitted_from"], printed["fitted_from"]);
  EXPECT_THROW(pdr::protocol::parse_user_calibration({{"fitted_from", "a phone"}}), std::invalid_argument);
}
