#include "core/lever_arm.hpp"

#include <cmath>

#include "core/attitude.hpp"

namespace pdr {

std::optional<double> turn_rate_rad_s(std::span<const ImuFrame> frames) {
  const auto up = up_from_mean_acc(frames);  // the accelerometer reads up when held still
  if (!up) return std::nullopt;
  double sum = 0;
  int n = 0;
  for (const auto& f : frames) {
    if (!f.has_gyro || !f.gyro.allFinite()) continue;
    sum += f.gyro.dot(*up);
    ++n;
  }
  if (n == 0) return std::nullopt;
  return -sum / n;  // gyro . up is counter-clockwise seen from above
}

double lever_arm_lead_rad(double forward_m, double turn_rate_rad_s, double speed_m_s) {
  if (!(speed_m_s > 0) || !std::isfinite(speed_m_s) || !std::isfinite(turn_rate_rad_s)) return 0;
  return std::atan(forward_m * turn_rate_rad_s / speed_m_s);
}

}  // namespace pdr
