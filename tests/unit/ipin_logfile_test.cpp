#include <gtest/gtest.h>

#include <cmath>

#include "protocol/recording_formats.hpp"

using namespace pdr::protocol;

namespace {

const char* kHeader =
    "% LogFile created by the 'GetSensorData' App for Android.\n"
    "% Phone used for this logfile:\n"
    "% Manufacturer:            \tsamsung\n"
    "% Model:                   \tSM-A520F\n"
    "% API Android version:     \t26\n"
    "% Magnetometer data:  "
    "\t'MAGN;AppTimestamp(s);SensorTimestamp(s);Mag_X(uT);;Mag_Y(uT);Mag_Z(uT);Accuracy(integer)'\n"
    "%\n";

SourceFile logfile(std::string body) { return {"trial.txt", std::string(kHeader) + body}; }

}  // namespace

TEST(IpinLogfileTest, ReadsSensorsOnTheSensorClockAndTheClockOffset) {
  const pdr::Recording r = parse_recording(
      Source{"trial.txt",
             false,
             {logfile("MAGN;0.0527;65093.5402;-2.10000;-34.14000;-45.42000;0\n"
                      "GYRO;0.0536;65093.5461;-0.78496;-0.53878;0.09835;3\n"
                      "ACCE;0.0542;65093.5471;-1.01514;8.26000;6.21535;3\n"
                      "MAGN;0.0563;65093.5602;-2.40000;;-34.08000;-45.66000;0\n"  // with the header's empty field
                      "ACCE;0.0580;65093.5672;0.22505;8.30788;8.50420;3\n"
                      "ACCE;0.0650;65093.5871;0.04788;7.27837;7.94636;3\n"
                      "PRES;0.1198;65093.6620;976.2273;3\n"
                      "WIFI;0.2;0.2;eduroam;00:11:22:33:44:55;2412;-70\n"
                      "SOUN;0.0676;3093.40;0.09441;73.48\n")}});
  EXPECT_EQ(r.format, "ipin-logfile");
  EXPECT_EQ(r.device, "samsung SM-A520F");
  EXPECT_EQ(r.metadata.at("android_api"), "26");
  ASSERT_EQ(r.accelerometer.size(), 3u);
  EXPECT_DOUBLE_EQ(r.accelerometer[0].t_s, 65093.5471);
  EXPECT_EQ(r.accelerometer[0].value, Eigen::Vector3d(-1.01514, 8.26, 6.21535));
  ASSERT_EQ(r.gyroscope.size(), 1u);
  ASSERT_EQ(r.magnetometer.size(), 2u);
  EXPECT_EQ(r.magnetometer[0].value, Eigen::Vector3d(-2.1, -34.14, -45.42));
  EXPECT_EQ(r.magnetometer[1].value, Eigen::Vector3d(-2.4, -34.08, -45.66));
  ASSERT_EQ(r.pressure.size(), 1u);
  EXPECT_DOUBLE_EQ(r.pressure[0].value, 976.2273);
  // App - Sensor of the three ACCE lines: -65093.4929, -65093.5092, -65093.5221 -> median.
  EXPECT_NEAR(r.common_minus_sensor_s, 0.0580 - 65093.5672, 1e-9);
  EXPECT_TRUE(r.problems.empty());  // WIFI and SOUN are valid lines, just not used
}

TEST(IpinLogfileTest, OrientationQuaternionFromTheRotationVector) {
  // x, y, z = sin(45 deg) * (0, 0, 1): a 90 degree turn about up.
  const double s = std::sqrt(0.5);
  const pdr::Recording r = parse_recording(Source{"trial.txt",
                                                  false,
                                                  {logfile("ACCE;0.05;100.00;0;0;9.8;3\n"
                                                           "AHRS;0.05;100.00;0;0;90;0;0;" +
                                                           std::to_string(s) + ";3\n")}});
  ASSERT_EQ(r.orientation.size(), 1u);
  const Eigen::Quaterniond& q = r.orientation[0].device_to_world;
  EXPECT_NEAR(q.w(), s, 1e-6);
  EXPECT_NEAR(q.z(), s, 1e-6);
  // The device's x axis (right) points north after the turn from east.
  EXPECT_TRUE((q * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY(), 1e-6));
}

TEST(IpinLogfileTest, LandmarksInLocalMetresAroundTheFirstOnTheCommonClock) {
  const pdr::Recording r = parse_recording(Source{"trial.txt",
                                                  false,
                                                  {logfile("ACCE;60.0;1060.0;0;0;9.8;3\n"
                                                           "POSI;61.4235;1;49.461316433032;11.110964442580;0;100\n"
                                                           "POSI;68.0502;2;49.462316433032;11.110964442580;-2;100\n"
                                                           "POSI;70.0;3;49.461316433032;11.111964442580;1;100\n")}});
  ASSERT_EQ(r.landmarks.size(), 3u);
  EXPECT_DOUBLE_EQ(r.landmark_origin_lat_deg, 49.461316433032);
  EXPECT_DOUBLE_EQ(r.landmark_origin_lon_deg, 11.110964442580);
  EXPECT_DOUBLE_EQ(r.landmarks[0].t_s, 61.4235);
  EXPECT_EQ(r.landmarks[0].east_m, 0);
  EXPECT_EQ(r.landmarks[0].north_m, 0);
  // Metres per degree at 49.46 deg N (standard series): 111218.7 north, 72493.6 east.
  EXPECT_NEAR(r.landmarks[1].north_m, 111.2186, 0.01);
  EXPECT_NEAR(r.landmarks[1].east_m, 0, 1e-9);
  EXPECT_EQ(r.landmarks[1].floor, -2);
  EXPECT_NEAR(r.landmarks[2].east_m, 72.4936, 0.01);
  EXPECT_EQ(r.landmarks[2].floor, 1);
}

TEST(IpinLogfileTest, CountsBadLinesPerTypeAndIgnoresOtherTypes) {
  std::string body;
  for (int i = 0; i < 20; ++i) {
    body += "ACCE;" + std::to_string(i * 0.02) + ";" + std::to_string(100 + i * 0.02) + ";0;0;9.8;3\n";
  }
  body += "ACCE;1.0;101.0;0;0;nan;3\n";  // line 28: NaN
  body += "GYRO;1.0;101.0;0;0;3\n";      // line 29: short
  body += "GYRO;1.1;101.1;0;0;0.1;3\n";
  body += "GNSS;1.2;1.2;49.4;11.1;300;0;5;0;10;8\n";
  body += "garbage\n";           // line 32: not a logfile line
  body += "ACCE;1.3;101.3;0;0";  // line 33: truncated
  const pdr::Recording r = parse_recording(Source{"trial.txt", false, {logfile(body)}});
  EXPECT_EQ(r.accelerometer.size(), 20u);
  EXPECT_EQ(r.gyroscope.size(), 1u);
  ASSERT_EQ(r.problems.size(), 3u);
  EXPECT_NE(r.problems[0].find("trial.txt: 1 of 26 lines skipped (1 wrong number of fields, first at line 32"),
            std::string::npos)
      << r.problems[0];
  EXPECT_NE(r.problems[1].find("trial.txt: ACCE: 2 of 22 lines skipped"), std::string::npos) << r.problems[1];
  EXPECT_NE(r.problems[1].find("1 truncated last line, first at line 33"), std::string::npos) << r.problems[1];
  EXPECT_NE(r.problems[2].find("trial.txt: GYRO: 1 of 2 lines skipped"), std::string::npos) << r.problems[2];
}

TEST(IpinLogfileTest, RejectsImpossibleValues) {
  std::string body = "ACCE;0.05;100.00;0;0;9.8;3\n";
  for (int i = 0; i < 10; ++i) body += "AHRS;0.05;" + std::to_string(100 + i) + ";0;0;0;0;0;0;3\n";
  body += "AHRS;0.05;200;0;0;0;0.9;0.9;0;3\n";  // |xyz| > 1: not a unit quaternion
  body += "POSI;61.4;1;95.0;11.1;0;100\n";      // latitude beyond 90
  const pdr::Recording r = parse_recording(Source{"trial.txt", false, {logfile(body)}});
  EXPECT_EQ(r.orientation.size(), 10u);
  EXPECT_TRUE(r.landmarks.empty());
  ASSERT_EQ(r.problems.size(), 2u);
  EXPECT_NE(r.problems[0].find("AHRS: 1 of 11 lines skipped (1 value out of range"), std::string::npos);
  EXPECT_NE(r.problems[1].find("POSI: 1 of 1 lines skipped (1 value out of range"), std::string::npos);
}

// The mall's logs (rewritten from the Indoor Location Competition 2.0) name the phone on one line.
TEST(IpinLogfileTest, ReadsThePhoneFromAOneLineHeader) {
  const pdr::Recording r = parse_recording(
      Source{"walk.txt",
             false,
             {SourceFile{"walk.txt",
                         "% LogFile in the format of the 'GetSensorData' App (LOPSI research group, CAR-CSIC),\n"
                         "% Phone: Brand:OPPO Model:PBCM10 AndroidName:8.1.0 APILevel:27\n"
                         "ACCE;0.118;0.118;-1.6558838;0.5003662;16.734985;2\n"}}});
  EXPECT_EQ(r.device, "OPPO PBCM10");
  EXPECT_EQ(r.metadata.at("android_api"), "27");
  EXPECT_EQ(r.accelerometer.size(), 1u);
}

// Found by tests/fuzz (recording_file): an accelerometer line whose AppTimestamp minus
// SensorTimestamp overflows gives no clock offset; taking it made the offset infinite, and
// the recording could no longer be written as a pdr-recording that reads back.
TEST(IpinLogfileTest, SkipsAReadingWhoseClocksGiveNoFiniteOffset) {
  const pdr::Recording r = parse_recording(Source{"trial.txt",
                                                  false,
                                                  {logfile("ACCE;1e308;-1e308;0.1;9.8;0.2;3\n"
                                                           "ACCE;0.0580;65093.5672;0.22505;8.30788;8.50420;3\n")}});
  EXPECT_DOUBLE_EQ(r.common_minus_sensor_s, 0.0580 - 65093.5672);
  ASSERT_EQ(r.accelerometer.size(), 1u);
  EXPECT_DOUBLE_EQ(r.accelerometer[0].t_s, 65093.5672);
  ASSERT_EQ(r.problems.size(), 1u);
  EXPECT_NE(r.problems[0].find("ACCE: 1 of 2 lines skipped (1 value out of range"), std::string::npos);
  const pdr::Recording back = parse_pdr_recording({"trial.pdrrec", serialize_pdr_recording(r)});
  EXPECT_EQ(back.common_minus_sensor_s, r.common_minus_sensor_s);
}
