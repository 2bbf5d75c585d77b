#include <gtest/gtest.h>

#include "protocol/recording_formats.hpp"

using namespace pdr::protocol;

namespace {

// Twelve accelerometer lines 5 ms apart, starting at 0.1 s.
std::string accelerometer_lines(int count = 12) {
  std::string out;
  for (int i = 0; i < count; ++i) out += std::to_string(0.1 + 0.005 * i) + " 0.5 -1.25 9.75\n";
  return out;
}

Source tyrex_folder(std::string accelerometer) {
  Source s{"Jakob_Nexus5_NoDist_Texting", true, {}};
  s.files.push_back({"accelerometer.txt", std::move(accelerometer)});
  s.files.push_back({"gyroscope-calibrated.txt", "0.105 0.01 -0.02 0.03\n0.110 0.04 0.05 0.06\n"});
  s.files.push_back(
      {"magnetometer.txt", "0.100 77.0 -84.2 381.2 62.3 -59.0 408.7\n0.120 77.5 -84.0 381.0 62.4 -59.1 408.8\n"});
  s.files.push_back({"groundtruth.csv",
                     "t_s,x_m,y_m,z_m,r11,r12,r13,r21,r22,r23,r31,r32,r33\n"
                     "2.4000,-1.3583,1.9141,1.4414,0.1,0.2,0.3,0.4,0.5,0.6,0.7,0.8,0.9\n"
                     "2.4167,-1.3578,1.9139,1.4451,1,0,0,0,1,0,0,0,1\n"});
  s.files.push_back({"record.properties", "[Device]\nManufacturer = LGE\nModel = Nexus 5\nOSVersion = 23\n"});
  s.files.push_back({"timeAlignment.txt", "  -2.4000000e+00\n"});
  return s;
}

}  // namespace

TEST(TyrexAttitudeTest, ReadsEveryStreamGroundTruthAndDevice) {
  const pdr::Recording r = parse_recording(tyrex_folder(accelerometer_lines()));
  EXPECT_EQ(r.format, "tyrex-attitude");
  EXPECT_EQ(r.name, "Jakob_Nexus5_NoDist_Texting");
  EXPECT_EQ(r.device, "LGE Nexus 5");
  EXPECT_EQ(r.metadata.at("android_api"), "23");
  ASSERT_EQ(r.accelerometer.size(), 12u);
  EXPECT_DOUBLE_EQ(r.accelerometer[0].t_s, 0.1);
  EXPECT_EQ(r.accelerometer[0].value, Eigen::Vector3d(0.5, -1.25, 9.75));
  ASSERT_EQ(r.gyroscope.size(), 2u);
  EXPECT_EQ(r.gyroscope[1].value, Eigen::Vector3d(0.04, 0.05, 0.06));
  ASSERT_EQ(r.magnetometer.size(), 2u);
  ASSERT_EQ(r.magnetometer_bias.size(), 2u);
  EXPECT_EQ(r.magnetometer[0].value, Eigen::Vector3d(77.0, -84.2, 381.2));  // uncalibrated
  EXPECT_EQ(r.magnetometer_bias[0].value, Eigen::Vector3d(62.3, -59.0, 408.7));
  EXPECT_EQ(r.magnetometer_bias[1].t_s, r.magnetometer[1].t_s);
  ASSERT_EQ(r.mocap.size(), 2u);
  // Already on the phone's clock: timeAlignment.txt is not applied again.
  EXPECT_DOUBLE_EQ(r.mocap[0].t_s, 2.4);
  EXPECT_EQ(r.mocap[0].position_m, Eigen::Vector3d(-1.3583, 1.9141, 1.4414));
  EXPECT_DOUBLE_EQ(r.mocap[0].rotation(0, 1), 0.2);  // row-major r11..r33
  EXPECT_DOUBLE_EQ(r.mocap[0].rotation(1, 0), 0.4);
  EXPECT_EQ(r.common_minus_sensor_s, 0);
  EXPECT_TRUE(r.problems.empty());
}

TEST(TyrexAttitudeTest, CalibrationFolderWithoutGroundTruth) {
  Source s = tyrex_folder(accelerometer_lines());
  s.name = "calib_mag_Nexus5_d1";
  std::erase_if(s.files, [](const SourceFile& f) { return f.name == "groundtruth.csv"; });
  const pdr::Recording r = parse_recording(s);
  EXPECT_TRUE(r.mocap.empty());
  EXPECT_EQ(r.magnetometer.size(), 2u);
}

TEST(TyrexAttitudeTest, SkipsAndCountsMalformedLinesWithoutShiftingTheStream) {
  std::string acc = accelerometer_lines(60);
  acc += "0.50 1 2\n";      // line 61: short
  acc += "0.51 1 x 3\n";    // line 62: text in a number field
  acc += "0.52 nan 2 3\n";  // line 63: NaN
  acc += "0.2 1 2 3\n";     // line 64: time going backwards
  acc += "0.53 1 2 3\n";    // line 65: fine
  acc += "0.54 1 2";        // line 66: truncated
  const pdr::Recording r = parse_recording(tyrex_folder(acc));
  ASSERT_EQ(r.accelerometer.size(), 61u);
  EXPECT_DOUBLE_EQ(r.accelerometer[59].t_s, 0.1 + 0.005 * 59);
  EXPECT_DOUBLE_EQ(r.accelerometer[60].t_s, 0.53);
  for (std::size_t i = 1; i < r.accelerometer.size(); ++i) {
    EXPECT_GT(r.accelerometer[i].t_s, r.accelerometer[i - 1].t_s);
  }
  ASSERT_EQ(r.problems.size(), 1u);
  const std::string& p = r.problems[0];
  EXPECT_EQ(p.rfind("accelerometer.txt: 5 of 66 lines skipped (", 0), 0u) << p;
  EXPECT_NE(p.find("1 wrong number of fields, first at line 61"), std::string::npos) << p;
  EXPECT_NE(p.find("2 not a finite number, first at line 62"), std::string::npos) << p;
  EXPECT_NE(p.find("1 time not increasing (sample dropped), first at line 64"), std::string::npos) << p;
  EXPECT_NE(p.find("1 truncated last line, first at line 66"), std::string::npos) << p;
}

TEST(TyrexAttitudeTest, TooManyBadLinesThrowNamingFileAndLine) {
  std::string acc = accelerometer_lines(5) + "0.2 a b c\n0.3 a b c\n";
  try {
    parse_recording(tyrex_folder(acc));
    FAIL() << "2 bad lines of 7 should throw";
  } catch (const FormatError& e) {
    EXPECT_EQ(e.file, "accelerometer.txt");
    EXPECT_EQ(e.line, 6u);
  }
}

TEST(TyrexAttitudeTest, EmptyAccelerometerFileThrows) { EXPECT_THROW(parse_recording(tyrex_folder("")), FormatError); }
