#pragma once
// Plane angles: wrapping, unit conversion and circular statistics. Radians throughout, but for
// the degree helpers that say so.

#include <cmath>
#include <limits>
#include <numbers>
#include <span>

namespace pdr {

/// The same angle in (-pi, pi].
inline double wrap_angle(double rad) {
  double w = std::remainder(rad, 2 * std::numbers::pi);
  return w <= -std::numbers::pi ? w + 2 * std::numbers::pi : w;
}

/// The same angle in degrees, in [0, 360): a compass heading.
inline double wrap_degrees(double deg) {
  deg = std::fmod(deg, 360.0);
  return deg < 0 ? deg + 360.0 : deg;
}

/// Radians to degrees and back, for settings and reports.
inline constexpr double deg_to_rad(double deg) { return deg * (std::numbers::pi / 180); }
inline constexpr double rad_to_deg(double rad) { return rad * (180 / std::numbers::pi); }

/// The mean direction of angles added one at a time: the direction of the sum of their unit
/// vectors (an arithmetic mean would put the mean of 350 and 10 degrees at 180).
class CircularMean {
 public:
  void add(double rad) {
    sin_sum_ += std::sin(rad);
    cos_sum_ += std::cos(rad);
  }
  /// In (-pi, pi]; 0 when nothing was added.
  double value() const { return std::atan2(sin_sum_, cos_sum_); }

 private:
  double sin_sum_ = 0, cos_sum_ = 0;
};

/// The angle c among the samples that minimises sum |wrap(a - c)|: unlike the circular mean, a
/// few samples pointing the opposite way do not pull it. 0 when empty; quadratic in the count.
inline double circular_median(std::span<const double> angles) {
  double best = 0, best_cost = std::numeric_limits<double>::infinity();
  for (double c : angles) {
    double cost = 0;
    for (double a : angles) cost += std::abs(wrap_angle(a - c));
    if (cost < best_cost) {
      best_cost = cost;
      best = c;
    }
  }
  return best;
}

}  // namespace pdr
