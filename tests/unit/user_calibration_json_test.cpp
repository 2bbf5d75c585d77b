#include "protocol/user_calibration_json.hpp"

#include <gtest/gtest.h>

#include <string>

#include "tests/support/refusal.hpp"

using namespace pdr;

namespace {

std::string error_of(const nlohmann::json& j) {
  return test::refusal_of([&] { protocol::parse_user_calibration(j); });
}

}  // namespace

TEST(UserCalibrationJsonTest, ACalibrationReadsBackAsItWasWritten) {
  const nlohmann::json given = {
      {"stride", {{"Pocket", {{"a", 0.2}, {"b", 0.01}, {"c", 0.3}}}}},
      {"magnetometer",
       {{"model", "sphere"}, {"offset_ut", {60, -55, 410}}, {"soft_iron", {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}}}},
      {"declination_deg", -3.5},
      {"height_m", 1.8},
      {"fitted_from", {{"name", "calib_mag_Nexus5_d1"}, {"readings", 1391}}}};
  const UserCalibration c = protocol::parse_user_calibration(given);
  EXPECT_EQ(c.stride.params(Pose::Pocket).c, 0.3);
  ASSERT_TRUE(c.magnetometer);
  EXPECT_EQ(c.magnetometer->offset_ut, Eigen::Vector3d(60, -55, 410));
  EXPECT_EQ(c.declination_deg, -3.5);
  EXPECT_EQ(c.height_m, 1.8);
  EXPECT_EQ(nlohmann::json::parse(c.fitted_from_json), given["fitted_from"]) << "kept as given";

  const UserCalibration again = protocol::parse_user_calibration(protocol::to_json(c));
  EXPECT_EQ(again.stride.params(Pose::Pocket).a, 0.2);
  EXPECT_EQ(again.magnetometer->offset_ut, c.magnetometer->offset_ut);
  EXPECT_EQ(again.declination_deg, -3.5);
  EXPECT_EQ(again.height_m, 1.8);
  EXPECT_EQ(again.fitted_from_json, c.fitted_from_json);
}

TEST(UserCalibrationJsonTest, AbsentKeysKeepTheDefaults) {
  const UserCalibration c = protocol::parse_user_calibration(nlohmann::json::object());
  EXPECT_FALSE(c.magnetometer) << "learnt online";
  EXPECT_EQ(c.declination_deg, 0);
  EXPECT_FALSE(c.height_m);
  EXPECT_TRUE(c.fitted_from_json.empty());
  EXPECT_FALSE(protocol::to_json(c).contains("fitted_from"));
  EXPECT_TRUE(
      protocol::parse_user_calibration({{"magnetometer", nullptr}, {"fitted_from", nullptr}}).fitted_from_json.empty());
}

TEST(UserCalibrationJsonTest, EachRefusalNamesItsField) {
  EXPECT_EQ(error_of(nlohmann::json::array()), "calibration: must be a JSON object");
  EXPECT_NE(error_of({{"declination_deg", 181}}).find("declination_deg"), std::string::npos);
  EXPECT_NE(error_of({{"declination_deg", "north"}}).find("declination_deg"), std::string::npos);
  EXPECT_NE(error_of({{"height_m", 3.0}}).find("height_m"), std::string::npos);
  EXPECT_EQ(error_of({{"fitted_from", "a phone"}}), "fitted_from: must be an object");
  EXPECT_EQ(error_of({{"colour", 1}}), "colour: unknown calibration field");
  EXPECT_NE(error_of({{"stride", {{"Hopping", {{"a", 1}, {"b", 0}, {"c", 0}}}}}}), "accepted");
  EXPECT_NE(error_of({{"magnetometer", {{"model", "sphere"}}}}), "accepted");
}
