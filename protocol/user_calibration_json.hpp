#pragma once
// JSON form of a user's calibration (core/pipeline.hpp's UserCalibration), as the daemon's REST
// API, its store and `pdr run --calibration` carry it:
//   {"stride": {"Holding": {"a":..,"b":..,"c":..}, ...},   (any subset of poses)
//    "magnetometer": { see protocol/magnetometer_calibration_json.hpp },
//    "declination_deg": 2.5,
//    "height_m": 1.75,
//    "fitted_from": {...}}   (what the magnetometer part was fitted from: pdr magcal --json
//                            prints its recording's name, format, readings and field CVs)
// Every key is optional; absent ones keep their defaults. `pdr magcal --json` prints one.

#include <nlohmann/json.hpp>

#include "core/pipeline.hpp"

namespace pdr::protocol {

/// Throws std::invalid_argument naming the offending field.
UserCalibration parse_user_calibration(const nlohmann::json& j);
nlohmann::json to_json(const UserCalibration& calibration);

}  // namespace pdr::protocol
