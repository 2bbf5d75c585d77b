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
#include <optional>
#include <span>
#include <string>

#include "core/magnetometer_calibration.hpp"

namespace pdr {

void to_json(nlohmann::json& j, const MagCalibration& calibration);

/// Throws std::invalid_argument naming the field for anything missing, of the wrong type,
/// not finite, an offset beyond 10000 microtesla, or a soft-iron matrix whose determinant
/// is not positive.
void from_json(const nlohmann::json& j, MagCalibration& calibration);

/// The part of a user calibration (core/pipeline.hpp's UserCalibration) a fit gives:
///   {"magnetometer": calibration, "fitted_from": {"name", "format", "readings",
///    "magnitude_cv": {"raw", "calibrated", "android"}}}
/// `raw_ut`: the readings fitted; `android_cv`: the magnitude CV of the phone's own
/// calibrated field, where the source has it (null otherwise).
nlohmann::json fitted_calibration_json(const MagCalibration& calibration, std::span<const Eigen::Vector3d> raw_ut,
                                       const std::string& name, const std::string& format,
                                       std::optional<double> android_cv = std::nullopt);

}  // namespace pdr
