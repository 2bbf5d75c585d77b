#include "protocol/sensor_server.hpp"

#include <nlohmann/json.hpp>

#include "protocol/json_events.hpp"

namespace pdr::protocol {

namespace {

using nlohmann::json;

struct TypeName {
  const char* name;
  SensorType sensor;
  std::size_t values;  // used, from the front of "values"
};
// Uncalibrated magnetometer and accelerometer carry their bias estimates after x, y, z.
constexpr TypeName kTypes[] = {
    {"android.sensor.accelerometer", SensorType::Accelerometer, 3},
    {"android.sensor.accelerometer_uncalibrated", SensorType::Accelerometer, 3},
    {"android.sensor.gyroscope", SensorType::Gyroscope, 3},
    {"android.sensor.gyroscope_uncalibrated", SensorType::Gyroscope, 3},
    {"android.sensor.magnetic_field", SensorType::Magnetometer, 3},
    {"android.sensor.magnetic_field_uncalibrated", SensorType::Magnetometer, 3},
    {"android.sensor.pressure", SensorType::Pressure, 1},
};

Parsed<std::optional<AppReading>> failure(WireError code, std::string detail) {
  return {std::nullopt, {code, std::move(detail)}};
}

}  // namespace

bool sensor_server_type_used(std::string_view type) {
  for (const auto& t : kTypes) {
    if (type == t.name) return true;
  }
  return false;
}

std::string sensor_server_target(const std::vector<std::string>& types) {
  std::string array = "[";
  for (const auto& t : types) array += (array.size() > 1 ? ",\"" : "\"") + t + "\"";
  array += "]";
  std::string out = "/sensors/connect?types=";
  static constexpr char kHex[] = "0123456789ABCDEF";
  for (unsigned char c : array) {
    const bool plain = std::isalnum(c) || c == '.' || c == '_' || c == '-';
    if (plain) {
      out += static_cast<char>(c);
    } else {
      out += '%';
      out += kHex[c >> 4];
      out += kHex[c & 15];
    }
  }
  return out;
}

Parsed<std::optional<AppReading>> parse_sensor_server_message(std::string_view text) {
  if (text.size() > kMaxSensorServerMessageBytes) return failure(WireError::too_large, "message: too long");
  if (!json_depth_at_most(text)) return failure(WireError::malformed_json, "message: nested too deep");
  const json doc = json::parse(text, nullptr, false);
  if (doc.is_discarded()) return failure(WireError::malformed_json, "message: not valid JSON");
  if (!doc.is_object()) return failure(WireError::wrong_type, "message: must be an object");
  const auto type = doc.find("type");
  if (type == doc.end()) return failure(WireError::missing_field, "type: required");
  if (!type->is_string()) return failure(WireError::wrong_type, "type: must be a string");
  const TypeName* known = nullptr;
  for (const auto& t : kTypes) {
    if (type->get_ref<const std::string&>() == t.name) known = &t;
  }
  if (!known) return {std::optional<AppReading>{}, {}};
  const auto values = doc.find("values");
  const auto timestamp = doc.find("timestamp");
  if (values == doc.end()) return failure(WireError::missing_field, "values: required");
  if (timestamp == doc.end()) return failure(WireError::missing_field, "timestamp: required");
  if (!values->is_array() || values->size() < known->values) {
    return failure(WireError::wrong_type,
                   "values: must be an array of at least " + std::to_string(known->values) + " numbers");
  }
  // Timestamps beyond int64 are not a clock; the parser has turned them into doubles.
  if (!timestamp->is_number_integer() || timestamp->get<std::int64_t>() < 0) {
    return failure(WireError::wrong_type, "timestamp: must be a non-negative integer (ns)");
  }
  AppReading r{known->sensor, timestamp->get<std::int64_t>(), {0, 0, 0}};
  for (std::size_t k = 0; k < known->values; ++k) {
    const json& v = (*values)[k];
    if (!v.is_number()) return failure(WireError::wrong_type, "values[" + std::to_string(k) + "]: must be a number");
    r.value[static_cast<Eigen::Index>(k)] = v.get<double>();
  }
  return {std::optional<AppReading>{r}, {}};
}

}  // namespace pdr::protocol
