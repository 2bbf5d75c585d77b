#pragma once
// JSON form of a magnetometer calibration, as tools print it and the daemon's calibration
// upload carries it:
//   {"model": "ellipsoid" | "sphere" | "none",
//    "offset_ut": [x, y, z],                    hard iron, microtesla
//    "soft_iron": [[...], [...], [...]],        row-major 3x3
//    "field_ut": 47.1, "residual": 0.006, "coverage": 0.81, "samples": 1391,
//    "ellipsoid_issue": "none", "sphere_issue": "none"}
// Only model, offset_ut and soft_iron are required when reading; the rest describe the fit.

#include <nlohmann/json.hpp>

#include "core/magnetometer_calibration.hpp"

namespace pdr {

void to_json(nlohmann::json& j, const MagCalibration& calibration);

/// Throws std::invalid_argument naming the field for anything missing, of the wrong type,
/// not finite, an offset beyond 10000 microtesla, or a soft-iron matrix whose determinant
/// is not positive.
void from_json(const nlohmann::json& j, MagCalibration& calibration);

}  // namespace pdr
