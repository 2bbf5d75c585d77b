#include "protocol/user_calibration_json.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "protocol/magnetometer_calibration_json.hpp"

namespace pdr::protocol {

UserCalibration parse_user_calibration(const nlohmann::json& j) {
  if (!j.is_object()) throw std::invalid_argument("calibration: must be a JSON object");
  UserCalibration c;
  for (const auto& [key, value] : j.items()) {
    if (key == "stride") {
      c.stride.apply_json(value);
    } else if (key == "magnetometer") {
      if (!value.is_null()) {
        MagCalibration m;
        from_json(value, m);
        c.magnetometer = m;
      }
    } else if (key == "declination_deg") {
      if (!value.is_number() || !std::isfinite(value.get<double>()) || std::abs(value.get<double>()) > 180) {
        throw std::invalid_argument("declination_deg: must be a number of degrees in [-180, 180]");
      }
      c.declination_deg = value.get<double>();
    } else if (key == "fitted_from") {
      if (!value.is_object() && !value.is_null()) throw std::invalid_argument("fitted_from: must be an object");
      c.fitted_from_json = value.is_null() ? "" : value.dump();
    } else if (key == "height_m") {
      if (!value.is_number() || !(value.get<double>() > 0.5 && value.get<double>() < 2.5)) {
        throw std::invalid_argument("height_m: must be a number of metres between 0.5 and 2.5");
      }
      c.height_m = value.get<double>();
    } else {
      throw std::invalid_argument(key + ": unknown calibration field");
    }
  }
  return c;
}

nlohmann::json to_json(const UserCalibration& c) {
  nlohmann::json j = {{"stride", c.stride.to_json()}, {"declination_deg", c.declination_deg}};
  if (c.magnetometer) j["magnetometer"] = *c.magnetometer;
  if (c.height_m) j["height_m"] = *c.height_m;
  if (!c.fitted_from_json.empty()) j["fitted_from"] = nlohmann::json::parse(c.fitted_from_json);
  return j;
}

}  // namespace pdr::protocol
