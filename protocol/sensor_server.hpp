#pragma once
// SensorServer (Android; umer0586): the phone runs a WebSocket server; a client connects to
//   ws://PHONE:8080/sensors/connect?types=["android.sensor.accelerometer",...]
// and gets one JSON text message per reading:
//   {"type":"android.sensor.accelerometer","values":[x,y,z],"accuracy":3,"timestamp":<ns since boot>}
// Pure parsing and the connect target; pdrd's connector is server/sensor_server_connector.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "protocol/sample_assembler.hpp"
#include "protocol/wire_messages.hpp"

namespace pdr::protocol {

/// Larger messages are not SensorServer's (one reading is about 120 bytes).
inline constexpr std::size_t kMaxSensorServerMessageBytes = 4096;

/// True for the Android sensor types pdrd uses ("android.sensor.accelerometer", ...).
bool sensor_server_type_used(std::string_view type);

/// "/sensors/connect?types=[...]" with the JSON array percent-encoded; `types` are full
/// names ("android.sensor.gyroscope").
std::string sensor_server_target(const std::vector<std::string>& types);

/// One message. value: the reading, or nullopt for a type pdrd does not use. Errors:
/// too_large, malformed_json, wrong_type (type not a string, values not an array of
/// numbers or too short, timestamp not a non-negative integer), missing_field.
Parsed<std::optional<AppReading>> parse_sensor_server_message(std::string_view json);

}  // namespace pdr::protocol
