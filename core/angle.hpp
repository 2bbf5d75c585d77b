#pragma once
// Plane angles: wrapping and circular statistics, radians throughout.

#include <cmath>
#include <numbers>

namespace pdr {

/// The same angle in (-pi, pi].
inline double wrap_angle(double rad) {
  double w = std::remainder(rad, 2 * std::numbers::pi);
  return w <= -std::numbers::pi ? w + 2 * std::numbers::pi : w;
}

/// Radians to degrees and back, for settings and reports.
inline constexpr double deg_to_rad(double deg) { return deg * std::numbers::pi / 180; }
inline constexpr double rad_to_deg(double rad) { return rad * 180 / std::numbers::pi; }

}  // namespace pdr
