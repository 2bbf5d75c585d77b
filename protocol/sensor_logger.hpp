#pragma once
// Sensor Logger (Android, iOS; tszheichoi) "HTTP Push": every batch period the app POSTs
//   {"messageId": 12, "sessionId": "...", "deviceId": "...",
//    "payload": [{"name": "totalacceleration", "time": <UTC ns>, "values": {"x":..,"y":..,"z":..}}, ...]}
// Pure parsing; which streams pdrd takes and why is in protocol/PHONE_APPS.md.

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "core/gravity_sign.hpp"
#include "core/local_frame.hpp"
#include "protocol/sample_assembler.hpp"
#include "protocol/wire_messages.hpp"

namespace pdr::protocol {

/// The phone's own location (GNSS, Wi-Fi, cell), as the app's `location` sensor gives it.
struct AppLocation {
  std::int64_t time_ns = 0;  // UTC
  GeoPoint where;
  double accuracy_m = 0;  // the app's horizontalAccuracy: about a 68 % radius
};

/// Larger bodies are refused unparsed: 10 s of 6 sensors at 100 Hz is about 700 KB.
inline constexpr std::size_t kMaxSensorLoggerBodyBytes = 2 << 20;

struct SensorLoggerPush {
  std::uint64_t message_id = 0;  // counts the pushes of one session
  std::string session_id;        // as the app sends it (a UUID); not yet an id
  std::string device_id;         // as the app sends it (a UUID); not yet an id
  /// The readings pdrd uses, each stream in the app's order: acceleration with gravity,
  /// gyroscope (rad/s), magnetometer (uT), barometer (hPa).
  std::vector<AppReading> readings;
  std::vector<AppLocation> locations;  // in the app's order
  std::size_t ignored = 0;             // entries of sensors pdrd does not use (battery, ...)
  std::size_t dropped = 0;             // entries of used sensors with a missing, mistyped or non-finite field
  /// The acceleration came as `accelerometer` + `gravity` (iOS; Android phones without total
  /// acceleration). On iOS both are turned round (gravity reads down) unless the app's
  /// "Standardise Units & Frames" is on, and nothing in the push says which: `gravity_sign`
  /// holds this push's evidence (its gravity against the device-calibrated `magnetometer`),
  /// `android_fields` whether an entry had the `accuracy` only Android's entries carry.
  bool summed_gravity = false;
  bool android_fields = false;
  GravitySign gravity_sign;
};

/// Errors: too_large, malformed_json, wrong_type (not an object; payload not an array;
/// messageId not a non-negative integer; ids not strings), missing_field. A bad entry in
/// the payload is counted in `dropped`, not fatal: one odd reading never loses a push.
Parsed<SensorLoggerPush> parse_sensor_logger(std::string_view body);

}  // namespace pdr::protocol
