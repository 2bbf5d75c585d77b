#include "protocol/sensor_logger.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>

#include "protocol/json_events.hpp"
#include "protocol/text_lines.hpp"

namespace pdr::protocol {

namespace {

using nlohmann::json;

// The entries of one push, by the sensor names pdrd reads (lower case, as the app sends them).
struct Entries {
  std::vector<const json*> total_acceleration, accelerometer, gravity, gyroscope, gyroscope_uncalibrated, magnetometer,
      magnetometer_uncalibrated, barometer, location;
  std::vector<const json*>* of(std::string name) {
    std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return std::tolower(c); });
    if (name == "totalacceleration") return &total_acceleration;
    if (name == "accelerometer") return &accelerometer;
    if (name == "gravity") return &gravity;
    if (name == "gyroscope") return &gyroscope;
    if (name == "gyroscopeuncalibrated") return &gyroscope_uncalibrated;
    if (name == "magnetometer") return &magnetometer;
    if (name == "magnetometeruncalibrated") return &magnetometer_uncalibrated;
    if (name == "barometer") return &barometer;
    if (name == "location") return &location;
    return nullptr;
  }
};

// A number, or a string holding one (the app's file exports quote them); finite only.
std::optional<double> number(const json& v) {
  if (v.is_number()) return v.get<double>();
  if (v.is_string()) return parse_double(v.get_ref<const std::string&>());
  return std::nullopt;
}

// Nanoseconds since the epoch: an integer, a numeric string, or a double (rounded).
std::optional<std::int64_t> time_ns(const json& entry) {
  const auto it = entry.find("time");
  if (it == entry.end()) return std::nullopt;
  if (it->is_number_unsigned()) {
    const auto v = it->get<std::uint64_t>();
    if (v > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())) return std::nullopt;
    return static_cast<std::int64_t>(v);
  }
  if (it->is_string()) {
    const auto v = parse_int64(it->get_ref<const std::string&>());
    if (v && *v >= 0) return v;
    return std::nullopt;
  }
  if (it->is_number_float()) {
    const double v = it->get<double>();
    if (v >= 0 && v < 9.2e18) return std::llround(v);
  }
  return std::nullopt;
}

// values.{keys...} as numbers; nullopt when one is absent or not finite.
std::optional<Eigen::Vector3d> values(const json& entry, std::initializer_list<const char*> keys) {
  const auto it = entry.find("values");
  if (it == entry.end() || !it->is_object()) return std::nullopt;
  Eigen::Vector3d out{0, 0, 0};
  int i = 0;
  for (const char* key : keys) {
    const auto v = it->find(key);
    if (v == it->end()) return std::nullopt;
    const auto x = number(*v);
    if (!x) return std::nullopt;
    out[i++] = *x;
  }
  return out;
}

void read_xyz(const std::vector<const json*>& entries, SensorType sensor, SensorLoggerPush& push) {
  for (const json* e : entries) {
    const auto t = time_ns(*e);
    const auto v = values(*e, {"x", "y", "z"});
    if (!t || !v) {
      ++push.dropped;
      continue;
    }
    push.readings.push_back({sensor, *t, *v});
  }
}

// Readings of one stream by time, kept only while their times increase.
using TimedReadings = std::vector<std::pair<std::int64_t, Eigen::Vector3d>>;

// The entries' readings whose times increase; returns how many others were left out.
std::size_t increasing(const std::vector<const json*>& entries, TimedReadings& out) {
  std::size_t left_out = 0;
  for (const json* e : entries) {
    const auto t = time_ns(*e);
    const auto v = values(*e, {"x", "y", "z"});
    if (t && v && (out.empty() || *t > out.back().first)) {
      out.emplace_back(*t, *v);
    } else {
      ++left_out;
    }
  }
  return left_out;
}

// The latest of `readings` at or before `t` and at most `max_age_ns` older, or null. `at`
// keeps its place between calls: times mostly increase, so it moves forward (a backward
// time still finds the right one, at the cost of a short search back).
const Eigen::Vector3d* latest(const TimedReadings& readings, std::int64_t t, std::int64_t max_age_ns, std::size_t& at) {
  while (at + 1 < readings.size() && readings[at + 1].first <= t) ++at;
  while (at > 0 && readings[at].first > t) --at;
  if (readings.empty() || readings[at].first > t || t - readings[at].first > max_age_ns) return nullptr;
  return &readings[at].second;
}

// iOS (and Android phones asked for no total acceleration) send acceleration without
// gravity plus gravity: their sum is the accelerometer's reading. Each acceleration takes
// the latest gravity at or before its time (iOS gives both at the same times).
void read_acceleration_plus_gravity(const Entries& entries, SensorLoggerPush& push) {
  TimedReadings gravity;
  push.dropped += increasing(entries.gravity, gravity);
  std::size_t g = 0;
  for (const json* e : entries.accelerometer) {
    const auto t = time_ns(*e);
    const auto v = values(*e, {"x", "y", "z"});
    const Eigen::Vector3d* down = t ? latest(gravity, *t, std::numeric_limits<std::int64_t>::max(), g) : nullptr;
    if (!v || !down) {
      ++push.dropped;
      continue;
    }
    push.readings.push_back({SensorType::Accelerometer, *t, *v + *down});
  }
  push.summed_gravity = !entries.accelerometer.empty();
  // The evidence of the gravity's sign: each gravity reading against the latest calibrated
  // field at most 100 ms before it.
  TimedReadings field;
  increasing(entries.magnetometer, field);  // its bad entries are counted where it is read, or ignored
  std::size_t f = 0;
  for (const auto& [t, g_value] : gravity) {
    if (const auto* m = latest(field, t, 100'000'000, f)) push.gravity_sign.add(g_value, *m);
  }
}

Parsed<SensorLoggerPush> failure(WireError code, std::string detail) {
  return {std::nullopt, {code, std::move(detail)}};
}

std::optional<ParseError> read_string(const json& body, const char* key, std::string& out) {
  const auto it = body.find(key);
  if (it == body.end()) return ParseError{WireError::missing_field, std::string(key) + ": required"};
  if (!it->is_string()) return ParseError{WireError::wrong_type, std::string(key) + ": must be a string"};
  out = it->get<std::string>();
  return std::nullopt;
}

}  // namespace

Parsed<SensorLoggerPush> parse_sensor_logger(std::string_view body) {
  if (body.size() > kMaxSensorLoggerBodyBytes) {
    return failure(WireError::too_large, "body: more than " + std::to_string(kMaxSensorLoggerBodyBytes) + " bytes");
  }
  if (!json_depth_at_most(body)) return failure(WireError::malformed_json, "body: nested too deep");
  const json doc = json::parse(body, nullptr, false);
  if (doc.is_discarded()) return failure(WireError::malformed_json, "body: not valid JSON");
  if (!doc.is_object()) return failure(WireError::wrong_type, "body: must be an object");
  SensorLoggerPush push;
  const auto id = doc.find("messageId");
  if (id == doc.end()) return failure(WireError::missing_field, "messageId: required");
  if (!id->is_number_unsigned()) return failure(WireError::wrong_type, "messageId: must be a non-negative integer");
  push.message_id = id->get<std::uint64_t>();
  if (auto e = read_string(doc, "sessionId", push.session_id)) return {std::nullopt, *e};
  if (auto e = read_string(doc, "deviceId", push.device_id)) return {std::nullopt, *e};
  const auto payload = doc.find("payload");
  if (payload == doc.end()) return failure(WireError::missing_field, "payload: required");
  if (!payload->is_array()) return failure(WireError::wrong_type, "payload: must be an array");

  Entries entries;
  for (const json& e : *payload) {
    const auto name = e.is_object() ? e.find("name") : e.end();
    if (!e.is_object() || name == e.end() || !name->is_string()) {
      ++push.dropped;
      continue;
    }
    if (auto* list = entries.of(name->get<std::string>())) {
      list->push_back(&e);
      push.android_fields = push.android_fields || e.contains("accuracy");
    } else {
      ++push.ignored;
    }
  }
  // With gravity: Android's total acceleration, else acceleration + gravity. Gyroscope:
  // the calibrated one (bias removed), else raw. Magnetometer: raw, since pdrd learns the
  // hard iron itself and Android's own calibration jumps when it re-estimates, which pdrd
  // would take for a disturbance; else calibrated. The other variant is not used.
  if (!entries.total_acceleration.empty()) {
    read_xyz(entries.total_acceleration, SensorType::Accelerometer, push);
    push.ignored += entries.accelerometer.size() + entries.gravity.size();
  } else {
    read_acceleration_plus_gravity(entries, push);
  }
  const bool calibrated_gyro = !entries.gyroscope.empty();
  read_xyz(calibrated_gyro ? entries.gyroscope : entries.gyroscope_uncalibrated, SensorType::Gyroscope, push);
  push.ignored += calibrated_gyro ? entries.gyroscope_uncalibrated.size() : 0;
  const bool raw_mag = !entries.magnetometer_uncalibrated.empty();
  read_xyz(raw_mag ? entries.magnetometer_uncalibrated : entries.magnetometer, SensorType::Magnetometer, push);
  push.ignored += raw_mag ? entries.magnetometer.size() : 0;
  for (const json* e : entries.barometer) {
    const auto t = time_ns(*e);
    const auto v = values(*e, {"pressure"});
    if (!t || !v) {
      ++push.dropped;
      continue;
    }
    push.readings.push_back({SensorType::Pressure, *t, *v});
  }
  for (const json* e : entries.location) {
    const auto t = time_ns(*e);
    const auto v = values(*e, {"latitude", "longitude", "horizontalAccuracy"});
    if (!t || !v || std::abs(v->x()) > 90 || std::abs(v->y()) > 180 || !(v->z() > 0)) {
      ++push.dropped;
      continue;
    }
    push.locations.push_back({*t, {v->x(), v->y()}, v->z()});
  }
  return {std::move(push), {}};
}

}  // namespace pdr::protocol
