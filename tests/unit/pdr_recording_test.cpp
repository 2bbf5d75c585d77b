#include <gtest/gtest.h>

#include <cmath>

#include "protocol/recording_formats.hpp"

using namespace pdr::protocol;

namespace {

pdr::Recording parse_text(const std::string& text) {
  return parse_recording(Source{"walk.pdrrec", false, {{"walk.pdrrec", text}}});
}

// A recording using every field, with values that have no short decimal form.
pdr::Recording full_recording() {
  pdr::Recording r;
  r.name = "original";
  r.format = "ipin-logfile";
  r.device = "samsung SM-A520F";
  r.common_minus_sensor_s = -65093.49291234567;
  r.landmark_origin_lat_deg = 49.461316433032;
  r.landmark_origin_lon_deg = 11.11096444258;
  r.metadata["android_api"] = "26";
  for (int i = 0; i < 5; ++i) {
    const double t = 65093.5 + i / 3.0;
    r.accelerometer.push_back({t, {std::sqrt(2.0) * i, -1.0 / 3, 9.80665}});
    r.gyroscope.push_back({t + 1e-4, {1e-300, -0.0, 5e-324}});
    r.magnetometer.push_back({t + 2e-4, {77.04773, -84.20563, 381.19507}});
    r.magnetometer_bias.push_back({t + 2e-4, {62.36328, -58.996582, 408.76617}});
    r.pressure.push_back({t, 976.2273 + i * 0.1});
    r.orientation.push_back({t, Eigen::Quaterniond(Eigen::AngleAxisd(0.3 * i, Eigen::Vector3d(1, 2, 3).normalized()))});
    pdr::MocapPose pose;
    pose.t_s = t;
    pose.position_m = {-1.3583, 1.9141, 1.4414 + i};
    pose.rotation = Eigen::AngleAxisd(0.1 * i, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    r.mocap.push_back(pose);
    r.true_step_times_s.push_back(t);
    r.landmarks.push_back({t + 0.5, 1.7329 * i, -4.54112, i - 2});
  }
  r.true_step_times_s.push_back(r.true_step_times_s.back());  // two feet in one sample
  return r;
}

template <class Sample>
void expect_same_times(const std::vector<Sample>& a, const std::vector<Sample>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].t_s, b[i].t_s);
}

}  // namespace

TEST(PdrRecordingTest, ParsesTheDocumentedExample) {
  const pdr::Recording r = parse_text(
      "pdr-recording 1\n"
      "#device: LGE Nexus 5\n"
      "#source_format: tyrex-attitude\n"
      "#common_minus_sensor_s: 0\n"
      "# a comment\n"
      "A 0.365414157 -1.9303436 2.060669 9.3823395\n"
      "G 0.415768161 -0.24728394 0.63090515 0.29013062\n"
      "A 0.370449557 -1.8765411 2.0800934 9.430481\n"
      "M 0.40569736 77.04773 -84.20563 381.19507\n"
      "B 0.40569736 62.36328 -58.996582 408.76617\n"
      "P 0.41 976.2273\n"
      "Q 0.42 1 0 0 0\n"
      "T 2.4 -1.3583 1.9141 1.4414 1 0 0 0 1 0 0 0 1\n"
      "S 3.1\n"
      "L 61.4235 0 0 0\n");
  EXPECT_EQ(r.format, "pdr-recording");
  EXPECT_EQ(r.device, "LGE Nexus 5");
  EXPECT_EQ(r.metadata.at("source_format"), "tyrex-attitude");
  EXPECT_EQ(r.metadata.size(), 1u);
  ASSERT_EQ(r.accelerometer.size(), 2u);
  EXPECT_EQ(r.accelerometer[1].value, Eigen::Vector3d(-1.8765411, 2.0800934, 9.430481));
  EXPECT_EQ(r.gyroscope.size(), 1u);
  EXPECT_EQ(r.magnetometer.size(), 1u);
  EXPECT_EQ(r.magnetometer_bias.size(), 1u);
  EXPECT_EQ(r.pressure.size(), 1u);
  EXPECT_EQ(r.orientation.size(), 1u);
  EXPECT_EQ(r.mocap.size(), 1u);
  EXPECT_EQ(r.true_step_times_s, std::vector<double>{3.1});
  EXPECT_EQ(r.landmarks.size(), 1u);
  EXPECT_TRUE(r.problems.empty());
}

TEST(PdrRecordingTest, RoundTripKeepsEveryValueExactly) {
  const pdr::Recording a = full_recording();
  const std::string text = serialize_pdr_recording(a);
  const pdr::Recording b = parse_text(text);
  EXPECT_TRUE(b.problems.empty());
  EXPECT_EQ(b.device, a.device);
  EXPECT_EQ(b.common_minus_sensor_s, a.common_minus_sensor_s);
  EXPECT_EQ(b.landmark_origin_lat_deg, a.landmark_origin_lat_deg);
  EXPECT_EQ(b.landmark_origin_lon_deg, a.landmark_origin_lon_deg);
  EXPECT_EQ(b.metadata.at("android_api"), "26");
  EXPECT_EQ(b.metadata.at("source_format"), "ipin-logfile");
  expect_same_times(a.accelerometer, b.accelerometer);
  for (std::size_t i = 0; i < a.accelerometer.size(); ++i) {
    EXPECT_EQ(a.accelerometer[i].value, b.accelerometer[i].value);
    EXPECT_EQ(a.gyroscope[i].value, b.gyroscope[i].value);
    EXPECT_EQ(a.magnetometer[i].value, b.magnetometer[i].value);
    EXPECT_EQ(a.magnetometer_bias[i].value, b.magnetometer_bias[i].value);
    EXPECT_EQ(a.pressure[i].value, b.pressure[i].value);
    EXPECT_EQ(a.orientation[i].device_to_world.coeffs(), b.orientation[i].device_to_world.coeffs());
    EXPECT_EQ(a.mocap[i].position_m, b.mocap[i].position_m);
    EXPECT_EQ(a.mocap[i].rotation, b.mocap[i].rotation);
    EXPECT_EQ(a.landmarks[i].east_m, b.landmarks[i].east_m);
    EXPECT_EQ(a.landmarks[i].north_m, b.landmarks[i].north_m);
    EXPECT_EQ(a.landmarks[i].floor, b.landmarks[i].floor);
  }
  expect_same_times(a.gyroscope, b.gyroscope);
  expect_same_times(a.magnetometer, b.magnetometer);
  expect_same_times(a.magnetometer_bias, b.magnetometer_bias);
  expect_same_times(a.pressure, b.pressure);
  expect_same_times(a.orientation, b.orientation);
  expect_same_times(a.mocap, b.mocap);
  expect_same_times(a.landmarks, b.landmarks);
  EXPECT_EQ(a.true_step_times_s, b.true_step_times_s);
  // Serializing again gives the same text.
  EXPECT_EQ(serialize_pdr_recording(b), text);
}

TEST(PdrRecordingTest, MetadataValuesStayOnOneLine) {
  pdr::Recording r = full_recording();
  r.metadata["note"] = "two\nlines\r";
  r.device = "evil\nA 1 2 3 4";
  const pdr::Recording b = parse_text(serialize_pdr_recording(r));
  EXPECT_EQ(b.metadata.at("note"), "two lines");
  EXPECT_EQ(b.device, "evil A 1 2 3 4");
  EXPECT_EQ(b.accelerometer.size(), r.accelerometer.size());
}

TEST(PdrRecordingTest, CountsBadLinesPerStream) {
  std::string text = "pdr-recording 1\n";
  for (int i = 0; i < 30; ++i) text += "A " + std::to_string(i * 0.01) + " 0 0 9.8\n";
  text += "A 0.05 0 0 9.8\n";   // line 32: time going backwards
  text += "X 0.3 1\n";          // line 33: unknown code
  text += "Q 0.3 2 0 0 0\n";    // line 34: not a unit quaternion
  text += "A 0.4 0 inf 9.8\n";  // line 35: infinite
  text += "A 0.5 0 0";          // line 36: truncated
  const pdr::Recording r = parse_text(text);
  EXPECT_EQ(r.accelerometer.size(), 30u);
  EXPECT_TRUE(r.orientation.empty());
  ASSERT_EQ(r.problems.size(), 3u);
  EXPECT_NE(r.problems[0].find("walk.pdrrec: 1 of 35 lines skipped (1 unknown sensor code, first at line 33"),
            std::string::npos)
      << r.problems[0];
  EXPECT_NE(r.problems[1].find("walk.pdrrec: A (accelerometer): 3 of 33 lines skipped"), std::string::npos)
      << r.problems[1];
  EXPECT_NE(r.problems[2].find("Q (orientation): 1 of 1 lines skipped"), std::string::npos) << r.problems[2];
}

TEST(PdrRecordingTest, RejectsOtherVersionsAndBadNumericMetadata) {
  try {
    parse_text("pdr-recording 2\nA 0 0 0 9.8\n");
    FAIL() << "version 2 is not known";
  } catch (const FormatError& e) {
    EXPECT_EQ(e.file, "walk.pdrrec");
    EXPECT_EQ(e.line, 1u);
  }
  try {
    parse_text("pdr-recording 1\n#common_minus_sensor_s: soon\nA 0 0 0 9.8\n");
    FAIL() << "a clock offset must be a number";
  } catch (const FormatError& e) {
    EXPECT_EQ(e.line, 2u);
  }
  EXPECT_THROW(parse_text("pdr-recording 1\n#device: no samples\n"), FormatError);
}
