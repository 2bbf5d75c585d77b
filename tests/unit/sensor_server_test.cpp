// SensorServer's per-reading messages and its connect target.
#include "protocol/sensor_server.hpp"

#include <gtest/gtest.h>

using pdr::SensorType;
using namespace pdr::protocol;

TEST(SensorServerTest, ParsesOneReadingPerMessage) {
  const auto acc = parse_sensor_server_message(
      R"({"type":"android.sensor.accelerometer","values":[0.12,9.7,1.05],"accuracy":3,"timestamp":123456789012})");
  ASSERT_TRUE(acc) << acc.error.detail;
  ASSERT_TRUE(*acc.value);
  EXPECT_EQ((*acc.value)->sensor, SensorType::Accelerometer);
  EXPECT_EQ((*acc.value)->time_ns, 123456789012);
  EXPECT_EQ((*acc.value)->value, Eigen::Vector3d(0.12, 9.7, 1.05));
  // Uncalibrated magnetometer: x, y, z then the bias estimate; only the raw field is used.
  const auto mag = parse_sensor_server_message(
      R"({"type":"android.sensor.magnetic_field_uncalibrated","values":[20,-31,-40,1,2,3],"accuracy":2,"timestamp":5})");
  ASSERT_TRUE(mag && *mag.value);
  EXPECT_EQ((*mag.value)->value, Eigen::Vector3d(20, -31, -40));
  const auto pre =
      parse_sensor_server_message(R"({"type":"android.sensor.pressure","values":[1013.25],"timestamp":7})");
  ASSERT_TRUE(pre && *pre.value);
  EXPECT_EQ((*pre.value)->sensor, SensorType::Pressure);
  EXPECT_EQ((*pre.value)->value.x(), 1013.25);
  // A type pdrd does not use is no error.
  const auto light = parse_sensor_server_message(R"({"type":"android.sensor.light","values":[300],"timestamp":7})");
  ASSERT_TRUE(light);
  EXPECT_FALSE(*light.value);
}

TEST(SensorServerTest, RefusesMalformedMessagesNamingTheField) {
  auto code = [](const std::string& m) { return parse_sensor_server_message(m).error.code; };
  EXPECT_EQ(code(R"({"type":"android.sensor.accelerometer","values":[0.1,9.7)"), WireError::malformed_json);
  EXPECT_EQ(code(R"({"type":"android.sensor.accelerometer","values":[NaN,9.7,1],"timestamp":1})"),
            WireError::malformed_json);
  EXPECT_EQ(code(R"("hello")"), WireError::wrong_type);
  EXPECT_EQ(code(R"({"values":[1,2,3],"timestamp":1})"), WireError::missing_field);
  EXPECT_EQ(code(R"({"type":3,"values":[1,2,3],"timestamp":1})"), WireError::wrong_type);
  EXPECT_EQ(code(R"({"type":"android.sensor.gyroscope","timestamp":1})"), WireError::missing_field);
  EXPECT_EQ(code(R"({"type":"android.sensor.gyroscope","values":[1,2,3]})"), WireError::missing_field);
  EXPECT_EQ(code(R"({"type":"android.sensor.gyroscope","values":[1,2],"timestamp":1})"), WireError::wrong_type);
  EXPECT_EQ(code(R"({"type":"android.sensor.gyroscope","values":[1,"2",3],"timestamp":1})"), WireError::wrong_type);
  EXPECT_EQ(code(R"({"type":"android.sensor.gyroscope","values":[1,2,3],"timestamp":-1})"), WireError::wrong_type);
  EXPECT_EQ(code(R"({"type":"android.sensor.gyroscope","values":[1,2,3],"timestamp":1.5})"), WireError::wrong_type);
  EXPECT_EQ(code(R"({"type":"android.sensor.gyroscope","values":[1,2,3],"timestamp":18446744073709551615})"),
            WireError::wrong_type);
  EXPECT_EQ(code(std::string(kMaxSensorServerMessageBytes + 1, ' ')), WireError::too_large);
}

TEST(SensorServerTest, BuildsThePercentEncodedConnectTarget) {
  EXPECT_EQ(sensor_server_target({"android.sensor.accelerometer", "android.sensor.gyroscope"}),
            "/sensors/connect?types=%5B%22android.sensor.accelerometer%22%2C%22android.sensor.gyroscope%22%5D");
}
