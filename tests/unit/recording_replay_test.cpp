#include "core/recording_replay.hpp"

#include <gtest/gtest.h>

using namespace pdr;

TEST(RecordingReplayTest, MergesStreamsInTimeOrderKeepingSensorOrderOnTies) {
  Recording r;
  r.accelerometer = {{0.0, {0, 0, 9.8}}, {0.02, {0, 0, 9.8}}};
  r.gyroscope = {{0.01, {1, 0, 0}}, {0.02, {1, 0, 0}}};
  r.magnetometer = {{0.015, {20, 0, -40}}};
  r.pressure = {{0.005, 1013.25}};
  const auto s = interleave_samples(r);
  ASSERT_EQ(s.size(), 6u);
  const SensorType expected[] = {SensorType::Accelerometer, SensorType::Pressure,      SensorType::Gyroscope,
                                 SensorType::Magnetometer,  SensorType::Accelerometer, SensorType::Gyroscope};
  for (std::size_t i = 0; i < s.size(); ++i) EXPECT_EQ(s[i].sensor, expected[i]) << i;
  EXPECT_DOUBLE_EQ(s[1].value.x(), 1013.25);
}
