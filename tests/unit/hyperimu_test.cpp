// HyperIMU's CSV stream: the configured format, lines, and a splitter that survives any
// read boundaries.
#include "protocol/hyperimu.hpp"

#include <gtest/gtest.h>

using pdr::SensorType;
using namespace pdr::protocol;

TEST(HyperImuTest, ParsesTheFormatInTheAppsOrder) {
  const auto f = parse_hyperimu_format("timestamp, accelerometer,skip3,gyr,magnetic_field,pressure");
  EXPECT_TRUE(f.timestamp);
  EXPECT_FALSE(f.mac);
  ASSERT_EQ(f.sensors.size(), 5u);
  EXPECT_EQ(f.sensors[1].sensor, std::nullopt);
  EXPECT_EQ(f.sensors[1].values, 3u);
  EXPECT_EQ(f.fields(), 1u + 3 + 3 + 3 + 3 + 3);  // the app sends three values of every sensor
  EXPECT_EQ(to_string(f), "timestamp,accelerometer,skip3,gyroscope,magnetometer,pressure");
  EXPECT_FALSE(parse_hyperimu_format("acc").timestamp);
  EXPECT_EQ(to_string(parse_hyperimu_format("mac,timestamp,acc")), "mac,timestamp,accelerometer");
  EXPECT_EQ(to_string(parse_hyperimu_format("timestamp,mac,acc")), "timestamp,mac,accelerometer");
  for (const char* bad : {"", "gyroscope", "acc,timestamp", "acc,mac", "mac,mac,acc", "timestamp,timestamp,acc",
                          "acc,compass", "acc,skip0", "acc,skip", "acc,skip99"}) {
    EXPECT_THROW(parse_hyperimu_format(bad), std::invalid_argument) << bad;
  }
}

// The line of the app's own description: three values per sensor, a one-value sensor padded
// with zeros.
TEST(HyperImuTest, ALineGivesOneReadingPerUsedSensorAtItsTime) {
  const auto f = parse_hyperimu_format("timestamp,accelerometer,skip3,gyroscope,pressure");
  std::vector<AppReading> out;
  ASSERT_TRUE(parse_hyperimu_line("1698501144401,0.1,9.7,1.0,0,0,1,0.01,-0.02,0.003,1013.25,0.00,0.00", f, 0, out));
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out[0].sensor, SensorType::Accelerometer);
  EXPECT_EQ(out[0].time_ns, 1698501144401'000'000);
  EXPECT_EQ(out[0].value, Eigen::Vector3d(0.1, 9.7, 1.0));
  EXPECT_EQ(out[1].sensor, SensorType::Gyroscope);
  EXPECT_EQ(out[1].value, Eigen::Vector3d(0.01, -0.02, 0.003));
  EXPECT_EQ(out[2].sensor, SensorType::Pressure);
  EXPECT_EQ(out[2].value.x(), 1013.25);
  // Without a timestamp the caller's time is used.
  out.clear();
  ASSERT_TRUE(parse_hyperimu_line("0.1, 9.7, 1.0", parse_hyperimu_format("acc"), 42, out));
  EXPECT_EQ(out.at(0).time_ns, 42);
}

// The app's MAC-address option puts the address at the start of every line, as text.
TEST(HyperImuTest, TheMacAddressFieldIsPassedOverWhereverTheFormatPutsIt) {
  std::vector<AppReading> out;
  ASSERT_TRUE(parse_hyperimu_line("a4:50:46:12:9b:01,1698501144401,0.1,9.7,1.0",
                                  parse_hyperimu_format("mac,timestamp,acc"), 0, out));
  ASSERT_TRUE(parse_hyperimu_line("1698501144402,a4:50:46:12:9b:01,0.2,9.7,1.0",
                                  parse_hyperimu_format("timestamp,mac,acc"), 0, out));
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].time_ns, 1698501144401'000'000);
  EXPECT_EQ(out[1].time_ns, 1698501144402'000'000);
  EXPECT_EQ(out[1].value, Eigen::Vector3d(0.2, 9.7, 1.0));
  // Without `mac` in the format, the address makes the line one field too long.
  EXPECT_FALSE(parse_hyperimu_line("a4:50:46:12:9b:01,1698501144401,0.1,9.7,1.0",
                                   parse_hyperimu_format("timestamp,acc"), 0, out));
}

TEST(HyperImuTest, RefusesLinesWithTheWrongFieldsAppendingNothing) {
  const auto f = parse_hyperimu_format("timestamp,accelerometer,gyroscope");
  std::vector<AppReading> out;
  EXPECT_FALSE(parse_hyperimu_line("1,0.1,9.7,1.0,0,0", f, 0, out));      // one short
  EXPECT_FALSE(parse_hyperimu_line("1,0.1,9.7,1.0,0,0,0,0", f, 0, out));  // one too many
  EXPECT_FALSE(parse_hyperimu_line("1,0.1,9.7,1.0,0,0,NaN", f, 0, out));  // not finite
  EXPECT_FALSE(parse_hyperimu_line("1,0.1,9.7,1.0,0,0,abc", f, 0, out));
  EXPECT_FALSE(parse_hyperimu_line("1.5,0.1,9.7,1.0,0,0,0", f, 0, out));  // ms are integers
  EXPECT_FALSE(parse_hyperimu_line("-1,0.1,9.7,1.0,0,0,0", f, 0, out));
  EXPECT_FALSE(parse_hyperimu_line("99999999999999999,0.1,9.7,1.0,0,0,0", f, 0, out));  // beyond ns in int64
  EXPECT_TRUE(out.empty());
  // The log says why, in words.
  EXPECT_EQ(hyperimu_line_problem("1,0.1,9.7,1.0,0,0", f),
            "6 values per line, hyperimu-format 'timestamp,accelerometer,gyroscope' expects 7: set hyperimu-format "
            "(or the phone's hyperimu-device-formats) to the app's sensors in its order");
  EXPECT_EQ(hyperimu_line_problem("1,0.1,9.7,1.0,0,0,abc", f).rfind("a value is not a finite number", 0), 0u);
  // Where the fields show which of the app's options added them, the message says it.
  EXPECT_NE(hyperimu_line_problem("a4:50:46:12:9b:01,1,0.1,9.7,1.0,0,0,0", f).find("put mac first"), std::string::npos);
  EXPECT_NE(hyperimu_line_problem("1,a4:50:46:12:9b:01,0.1,9.7,1.0,0,0,0", f).find("put mac second"),
            std::string::npos);
  EXPECT_NE(hyperimu_line_problem("1,0.1,9.7,1.0,0,0,0,48.85,2.35,35.0", f).find("GPS option"), std::string::npos);
  EXPECT_NE(hyperimu_line_problem("1,0.1,9.7,1.0,0,0,0,$GPGGA,123519,4807.038", f).find("NMEA"), std::string::npos);
  EXPECT_EQ(hyperimu_line_problem("1,0.1,9.7,1.0,0,0,0,0,0,0", f).find("GPS"), std::string::npos);  // a sensor more?
}

TEST(HyperImuTest, SplitterSurvivesAnyReadBoundaryAndEitherTerminator) {
  const std::string stream = "1,2,3\r\n4,5,6#7,8,9\n\r\n#10,11,12\r\n13,14";
  for (std::size_t chunk = 1; chunk <= stream.size(); ++chunk) {
    LineSplitter splitter;
    std::vector<std::string> lines;
    for (std::size_t at = 0; at < stream.size(); at += chunk) {
      splitter.feed(std::string_view(stream).substr(at, chunk), [&](std::string_view l) { lines.emplace_back(l); });
    }
    EXPECT_EQ(lines, (std::vector<std::string>{"1,2,3", "4,5,6", "7,8,9", "10,11,12"})) << chunk;  // 13,14 unfinished
  }
}

TEST(HyperImuTest, SplitterDropsOverlongLinesAndKeepsGoing) {
  LineSplitter splitter;
  std::vector<std::string> lines;
  const std::string huge(3 * LineSplitter::kMaxLineBytes, '1');
  splitter.feed(huge, [&](std::string_view l) { lines.emplace_back(l); });
  splitter.feed(huge + "\n1,2,3\n", [&](std::string_view l) { lines.emplace_back(l); });
  EXPECT_EQ(lines, (std::vector<std::string>{"1,2,3"}));
  EXPECT_EQ(splitter.overlong(), 1u);
}
