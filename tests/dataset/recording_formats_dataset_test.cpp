#include "protocol/recording_formats.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include "clients/io/datasets.hpp"
#include "clients/io/load_recording.hpp"
#include "core/stream_stats.hpp"

using namespace pdr::protocol;

// One recording of each shared dataset, loaded from disk.
class RecordingFormatsDatasetTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto dir = pdr::io::datasets_dir();
    if (!dir) GTEST_SKIP() << "shared datasets not found (set PDR_DATASETS or see README)";
    datasets_ = *dir;
  }
  std::filesystem::path datasets_;
};

TEST_F(RecordingFormatsDatasetTest, TyrexAttitudeAt200HzWithMocapAt60Hz) {
  const pdr::Recording r = pdr::io::load_recording(datasets_ / "tyrex-attitude/Guillaume_Nexus5_NoDist_Texting");
  EXPECT_EQ(r.format, "tyrex-attitude");
  EXPECT_EQ(r.device, "LGE Nexus 5");
  EXPECT_TRUE(r.problems.empty());
  EXPECT_NEAR(pdr::stream_stats(r.accelerometer).rate_hz, 200, 5);
  EXPECT_NEAR(pdr::stream_stats(r.gyroscope).rate_hz, 200, 5);
  EXPECT_NEAR(pdr::stream_stats(r.magnetometer).rate_hz, 50, 2);
  EXPECT_NEAR(pdr::stream_stats(r.mocap).rate_hz, 60, 1);
  EXPECT_EQ(r.magnetometer_bias.size(), r.magnetometer.size());
  EXPECT_GT(pdr::stream_stats(r.accelerometer).duration_s, 100);
  // Gravity: the mean accelerometer magnitude is close to 9.81 m/s^2.
  double sum = 0;
  for (const auto& s : r.accelerometer) sum += s.value.norm();
  EXPECT_NEAR(sum / static_cast<double>(r.accelerometer.size()), 9.81, 0.5);
}

TEST_F(RecordingFormatsDatasetTest, TyrexCalibrationFolderHasNoGroundTruth) {
  const pdr::Recording r = pdr::io::load_recording(datasets_ / "tyrex-attitude/calib_mag_Nexus5_d1");
  EXPECT_TRUE(r.mocap.empty());
  EXPECT_GT(r.magnetometer.size(), 1000u);
}

// stats.csv: "#dir, user, phone, position, surface, duration(s), steps" per trace.
TEST_F(RecordingFormatsDatasetTest, OxfordTrueStepsMatchStatsCsvOnEveryTrace) {
  std::ifstream stats(datasets_ / "oxford-steps/stats.csv");
  ASSERT_TRUE(stats) << "oxford-steps/stats.csv";
  std::map<std::string, std::size_t> expected;
  for (std::string line; std::getline(stats, line);) {
    if (line.empty() || line[0] == '#') continue;
    const auto comma = line.find(',');
    const auto last = line.rfind(',');
    expected[line.substr(0, comma)] = std::stoul(line.substr(last + 1));
  }
  ASSERT_GE(expected.size(), 20u);
  for (const auto& [trace, steps] : expected) {
    const pdr::Recording r = pdr::io::load_recording(datasets_ / "oxford-steps" / trace);
    EXPECT_EQ(r.true_step_times_s.size(), steps) << trace;
    EXPECT_TRUE(r.problems.empty()) << trace;
  }
  // The sampling is irregular (1-9 ms intervals) at about 200 Hz, not the 100 Hz the
  // dataset's description suggests.
  const pdr::Recording r = pdr::io::load_recording(datasets_ / "oxford-steps/Samsung_Carmelo_Hard_Armband_1");
  EXPECT_NEAR(pdr::stream_stats(r.accelerometer).rate_hz, 200, 10);
  ASSERT_FALSE(r.true_step_times_s.empty());
  EXPECT_GE(r.true_step_times_s.front(), r.accelerometer.front().t_s);  // same clock
  EXPECT_LE(r.true_step_times_s.back(), r.accelerometer.back().t_s + 1);
}

TEST_F(RecordingFormatsDatasetTest, IpinLogfileLandmarksEqualPosiLines) {
  const auto path = datasets_ / "ipin2023-track3/IPIN2023_T3_TrainingTrial52_repetition01.txt";
  std::ifstream in(path);
  std::size_t posi_lines = 0;
  for (std::string line; std::getline(in, line);) posi_lines += line.rfind("POSI;", 0) == 0;
  const pdr::Recording r = pdr::io::load_recording(path);
  EXPECT_EQ(r.format, "ipin-logfile");
  EXPECT_EQ(r.device, "samsung SM-G930F");
  EXPECT_TRUE(r.problems.empty());
  EXPECT_EQ(r.landmarks.size(), posi_lines);
  EXPECT_EQ(posi_lines, 12u);
  EXPECT_EQ(r.landmarks.front().east_m, 0);
  EXPECT_NEAR(pdr::stream_stats(r.accelerometer).rate_hz, 50, 2);
  EXPECT_NEAR(pdr::stream_stats(r.pressure).rate_hz, 10, 1);
  EXPECT_EQ(r.orientation.size(), r.accelerometer.size());
  // The README: this walk goes down two floors and back, twice.
  int min_floor = 0;
  for (const auto& l : r.landmarks) min_floor = std::min(min_floor, l.floor);
  EXPECT_EQ(min_floor, -2);
  // Pressure in hPa near ground level; the common clock is the App clock that POSI uses.
  EXPECT_NEAR(r.pressure.front().value, 1000, 60);
  const double walk_start_common_s = r.accelerometer.front().t_s + r.common_minus_sensor_s;
  EXPECT_NEAR(walk_start_common_s, 0, 1);
  EXPECT_GT(r.landmarks.front().t_s, walk_start_common_s);
}

TEST_F(RecordingFormatsDatasetTest, ConvertedRecordingReadsBackUnchanged) {
  const pdr::Recording a = pdr::io::load_recording(datasets_ / "tyrex-attitude/calib_mag_Nexus5_d1");
  const std::string text = serialize_pdr_recording(a);
  const pdr::Recording b = parse_recording(Source{"c.pdrrec", false, {{"c.pdrrec", text}}});
  ASSERT_EQ(b.magnetometer.size(), a.magnetometer.size());
  for (std::size_t i = 0; i < a.magnetometer.size(); ++i) {
    ASSERT_EQ(b.magnetometer[i].t_s, a.magnetometer[i].t_s);
    ASSERT_EQ(b.magnetometer[i].value, a.magnetometer[i].value);
  }
  EXPECT_EQ(b.accelerometer.size(), a.accelerometer.size());
  EXPECT_EQ(b.device, a.device);
}
