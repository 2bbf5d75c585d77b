#pragma once
// Magnetometer readings passed through a fitted calibration, for the calibration's unit tests
// (synthetic distortions) and its dataset test (recorded sessions), which judge a fit by what
// it makes of the readings it was fitted on.

#include <Eigen/Core>
#include <vector>

#include "core/magnetometer_calibration.hpp"

namespace pdr::test {

inline std::vector<Eigen::Vector3d> calibrated(const MagCalibration& c, const std::vector<Eigen::Vector3d>& raw) {
  std::vector<Eigen::Vector3d> out;
  for (const auto& m : raw) out.push_back(apply(c, m));
  return out;
}

}  // namespace pdr::test
