// Sensor Logger's HTTP push bodies, written from the app's published format (awesome-sensor-
// logger: PUSHING.md, UNITS.md): Android and iOS, and malformed ones.
#include "protocol/sensor_logger.hpp"

#include <gtest/gtest.h>

#include <cmath>

using pdr::SensorType;
using namespace pdr::protocol;

namespace {

// Android: total acceleration (with gravity) and acceleration without it, both magnetometer
// variants, the phone's location.
const char* const kAndroidPush = R"({"messageId": 7, "sessionId": "3f2b9c1e-0d1a-4f7e-9a55-1c2d3e4f5a6b",
  "deviceId": "ad7e4997-ac64-4072-94f4-ebfbf84118ca", "payload": [
  {"name": "accelerometer", "time": 1698501144401773000, "values": {"z": 0.1, "y": 0.0, "x": 0.06}},
  {"name": "totalacceleration", "time": 1698501144401773000, "values": {"z": 9.9, "y": 0.1, "x": 0.2}, "accuracy": 3},
  {"name": "totalacceleration", "time": 1698501144411773000, "values": {"z": 9.8, "y": 0.2, "x": 0.3}},
  {"name": "gyroscope", "time": 1698501144402000000, "values": {"x": 0.01, "y": -0.02, "z": 0.003}},
  {"name": "gyroscopeuncalibrated", "time": 1698501144402000000, "values": {"x": 0.02, "y": -0.01, "z": 0.004}},
  {"name": "magnetometer", "time": 1698501144405000000, "values": {"x": 20.0, "y": -31.0, "z": -40.0}},
  {"name": "magnetometeruncalibrated", "time": 1698501144405000000, "values": {"x": 25.5, "y": -35.0, "z": -41.2}},
  {"name": "barometer", "time": 1698501144400000000, "values": {"relativeAltitude": 0.0, "pressure": 1013.25}},
  {"name": "location", "time": 1698501145514000000, "values": {"latitude": 48.1, "longitude": -11.5,
   "altitude": 520.0, "horizontalAccuracy": 4.5, "verticalAccuracy": 6.0, "speed": 1.2, "bearing": 90.0}}]})";

// iOS: acceleration without gravity and gravity at the same times; no total acceleration.
const char* const kIosPush = R"({"messageId": 0, "sessionId": "s", "deviceId": "iphone", "payload": [
  {"name": "gravity", "time": 1000000000, "values": {"x": 0.0, "y": -9.8, "z": 0.0}},
  {"name": "accelerometer", "time": 1000000000, "values": {"x": 0.5, "y": 0.25, "z": -0.5}},
  {"name": "gravity", "time": 1010000000, "values": {"x": 0.1, "y": -9.7, "z": 0.0}},
  {"name": "accelerometer", "time": 1010000000, "values": {"x": 1.0, "y": 0.5, "z": 0.0}},
  {"name": "accelerometer", "time": 1015000000, "values": {"x": 2.0, "y": 0.0, "z": 0.0}}]})";

std::vector<AppReading> of(const SensorLoggerPush& push, SensorType sensor) {
  std::vector<AppReading> out;
  for (const auto& r : push.readings) {
    if (r.sensor == sensor) out.push_back(r);
  }
  return out;
}

WireError error_of(const std::string& body) { return parse_sensor_logger(body).error.code; }

}  // namespace

TEST(SensorLoggerTest, AndroidTakesTotalAccelerationRawMagnetometerAndCalibratedGyroscope) {
  const auto parsed = parse_sensor_logger(kAndroidPush);
  ASSERT_TRUE(parsed) << parsed.error.detail;
  const auto& push = *parsed.value;
  EXPECT_EQ(push.message_id, 7u);
  EXPECT_EQ(push.session_id, "3f2b9c1e-0d1a-4f7e-9a55-1c2d3e4f5a6b");
  EXPECT_EQ(push.device_id, "ad7e4997-ac64-4072-94f4-ebfbf84118ca");
  const auto acc = of(push, SensorType::Accelerometer);
  ASSERT_EQ(acc.size(), 2u);
  EXPECT_EQ(acc[0].time_ns, 1698501144401773000);
  EXPECT_EQ(acc[0].value, Eigen::Vector3d(0.2, 0.1, 9.9));
  EXPECT_EQ(acc[1].value, Eigen::Vector3d(0.3, 0.2, 9.8));
  const auto gyr = of(push, SensorType::Gyroscope);
  ASSERT_EQ(gyr.size(), 1u);
  EXPECT_EQ(gyr[0].value, Eigen::Vector3d(0.01, -0.02, 0.003));
  const auto mag = of(push, SensorType::Magnetometer);
  ASSERT_EQ(mag.size(), 1u);
  EXPECT_EQ(mag[0].value, Eigen::Vector3d(25.5, -35.0, -41.2));
  const auto pre = of(push, SensorType::Pressure);
  ASSERT_EQ(pre.size(), 1u);
  EXPECT_EQ(pre[0].value.x(), 1013.25);
  EXPECT_EQ(push.dropped, 0u);
  // accelerometer (no gravity), gyroscopeuncalibrated, magnetometer
  EXPECT_EQ(push.ignored, 3u);
  ASSERT_EQ(push.locations.size(), 1u);
  EXPECT_EQ(push.locations[0].time_ns, 1698501145514000000);
  EXPECT_EQ(push.locations[0].where.lat_deg, 48.1);
  EXPECT_EQ(push.locations[0].where.lon_deg, -11.5);
  EXPECT_EQ(push.locations[0].accuracy_m, 4.5);
  // A location without its accuracy, or off the globe, cannot be weighed: dropped and counted.
  for (const char* bad :
       {R"({"latitude": 1, "longitude": 2})", R"({"latitude": 91, "longitude": 2, "horizontalAccuracy": 3})",
        R"({"latitude": 1, "longitude": 2, "horizontalAccuracy": 0})"}) {
    const auto odd =
        parse_sensor_logger(std::string(R"({"messageId": 1, "sessionId": "s", "deviceId": "d", "payload": [)"
                                        R"({"name": "location", "time": 5, "values": )") +
                            bad + "}]}");
    ASSERT_TRUE(odd) << bad;
    EXPECT_EQ(odd.value->dropped, 1u) << bad;
    EXPECT_TRUE(odd.value->locations.empty()) << bad;
  }
}

TEST(SensorLoggerTest, IosAddsGravityToTheAccelerationAtOrBeforeItsTime) {
  const auto parsed = parse_sensor_logger(kIosPush);
  ASSERT_TRUE(parsed) << parsed.error.detail;
  const auto acc = of(*parsed.value, SensorType::Accelerometer);
  ASSERT_EQ(acc.size(), 3u);
  EXPECT_TRUE(acc[0].value.isApprox(Eigen::Vector3d(0.5, -9.55, -0.5), 1e-12));
  EXPECT_TRUE(acc[1].value.isApprox(Eigen::Vector3d(1.1, -9.2, 0.0), 1e-12));
  EXPECT_TRUE(acc[2].value.isApprox(Eigen::Vector3d(2.1, -9.7, 0.0), 1e-12));  // the gravity of 1.010 s
  EXPECT_EQ(acc[2].time_ns, 1015000000);
}

TEST(SensorLoggerTest, RefusesBodiesThatAreNotAPushNamingTheField) {
  EXPECT_EQ(error_of(std::string(kAndroidPush).substr(0, 200)), WireError::malformed_json);  // truncated
  EXPECT_EQ(error_of("[]"), WireError::wrong_type);
  EXPECT_EQ(error_of(R"({"sessionId":"s","deviceId":"d","payload":[]})"), WireError::missing_field);
  EXPECT_EQ(error_of(R"({"messageId":"1","sessionId":"s","deviceId":"d","payload":[]})"), WireError::wrong_type);
  EXPECT_EQ(error_of(R"({"messageId":-1,"sessionId":"s","deviceId":"d","payload":[]})"), WireError::wrong_type);
  EXPECT_EQ(error_of(R"({"messageId":1,"deviceId":"d","payload":[]})"), WireError::missing_field);
  EXPECT_EQ(error_of(R"({"messageId":1,"sessionId":5,"deviceId":"d","payload":[]})"), WireError::wrong_type);
  EXPECT_EQ(error_of(R"({"messageId":1,"sessionId":"s","deviceId":"d"})"), WireError::missing_field);
  EXPECT_EQ(error_of(R"({"messageId":1,"sessionId":"s","deviceId":"d","payload":{}})"), WireError::wrong_type);
  EXPECT_EQ(error_of(R"({"messageId":1,"sessionId":"s","deviceId":"d","payload":[NaN]})"), WireError::malformed_json);
  EXPECT_EQ(error_of(std::string(kMaxSensorLoggerBodyBytes + 1, ' ')), WireError::too_large);
  const auto parsed = parse_sensor_logger(R"({"messageId":1,"sessionId":"s","deviceId":"d","payload":[]})");
  ASSERT_TRUE(parsed);
  EXPECT_TRUE(parsed.value->readings.empty());
}

TEST(SensorLoggerTest, DropsAndCountsBadReadingsKeepingTheGoodOnes) {
  const auto parsed = parse_sensor_logger(R"({"messageId":3,"sessionId":"s","deviceId":"d","payload":[
    {"name":"totalacceleration","time":1000,"values":{"x":"NaN","y":0,"z":9.8}},
    {"name":"totalacceleration","time":2000,"values":{"x":0,"y":0}},
    {"name":"totalacceleration","time":"3000","values":{"x":"0.5","y":"0","z":"9.8"}},
    {"name":"totalacceleration","time":-5,"values":{"x":0,"y":0,"z":9.8}},
    {"name":"totalacceleration","values":{"x":0,"y":0,"z":9.8}},
    {"name":"gyroscope","time":4000,"values":[1,2,3]},
    {"name":"barometer","time":4000,"values":{"pressure":true}},
    {"name":7}, 42, {"time":5},
    {"name":"TotalAcceleration","time":6000,"values":{"x":1e308,"y":0,"z":9.8}}]})");
  ASSERT_TRUE(parsed) << parsed.error.detail;
  const auto& push = *parsed.value;
  ASSERT_EQ(push.readings.size(), 2u);
  EXPECT_EQ(push.readings[0].time_ns, 3000);  // numbers as strings, as the app's exports write them
  EXPECT_EQ(push.readings[0].value, Eigen::Vector3d(0.5, 0, 9.8));
  EXPECT_EQ(push.readings[1].time_ns, 6000);  // names in any case
  EXPECT_EQ(push.dropped, 9u);
}

TEST(SensorLoggerTest, AccelerationWithoutGravityAloneIsNotUsable) {
  const auto parsed = parse_sensor_logger(R"({"messageId":3,"sessionId":"s","deviceId":"d","payload":[
    {"name":"accelerometer","time":1000,"values":{"x":0,"y":0,"z":0.1}}]})");
  ASSERT_TRUE(parsed);
  EXPECT_TRUE(parsed.value->readings.empty());
  EXPECT_EQ(parsed.value->dropped, 1u);  // no gravity to add
}

TEST(SensorLoggerTest, GravityIsPairedWithTheCalibratedFieldForItsSign) {
  // An iPhone upright in the north with the app's default frames: gravity reads down (-y),
  // the field dips below the horizon (-y too).
  const auto parsed = parse_sensor_logger(R"({"messageId": 0, "sessionId": "s", "deviceId": "iphone", "payload": [
    {"name": "magnetometer", "time": 995000000, "values": {"x": 0.0, "y": -40.0, "z": 20.0}},
    {"name": "magnetometer", "time": 1005000000, "values": {"x": 1.0, "y": -40.0, "z": 20.0}},
    {"name": "magnetometeruncalibrated", "time": 1005000000, "values": {"x": 300.0, "y": 80.0, "z": -90.0}},
    {"name": "gravity", "time": 1000000000, "values": {"x": 0.0, "y": -9.8, "z": 0.0}},
    {"name": "gravity", "time": 1010000000, "values": {"x": 0.1, "y": -9.7, "z": 0.0}},
    {"name": "gravity", "time": 1300000000, "values": {"x": 0.1, "y": -9.7, "z": 0.0}},
    {"name": "accelerometer", "time": 1000000000, "values": {"x": 0.5, "y": 0.25, "z": -0.5}}]})");
  ASSERT_TRUE(parsed) << parsed.error.detail;
  const auto& push = *parsed.value;
  EXPECT_TRUE(push.summed_gravity);
  EXPECT_FALSE(push.android_fields);
  // The third gravity reading's latest field is 295 ms old: not paired. The raw field, whose
  // offset here outweighs the Earth's, is not used.
  EXPECT_EQ(push.gravity_sign.pairs(), 2u);
  EXPECT_NEAR(push.gravity_sign.mean_cosine(), 40.0 / std::hypot(40.0, 20.0), 0.01);

  const auto android = parse_sensor_logger(kAndroidPush);
  ASSERT_TRUE(android);
  EXPECT_FALSE(android.value->summed_gravity);
  EXPECT_TRUE(android.value->android_fields);
  EXPECT_EQ(android.value->gravity_sign.pairs(), 0u);
}
