#include "core/magnetic_disturbance.hpp"

#include <algorithm>
#include <cmath>

namespace pdr {

std::optional<FieldGeometry> field_geometry(const Eigen::Vector3d& mag_ut, const Eigen::Vector3d& up) {
  if (!mag_ut.allFinite() || !up.allFinite()) return std::nullopt;
  const double field = mag_ut.norm();
  const double up_norm = up.norm();
  if (field == 0 || up_norm == 0) return std::nullopt;
  const double sin_dip = std::clamp(-mag_ut.dot(up) / (field * up_norm), -1.0, 1.0);
  return FieldGeometry{field, std::asin(sin_dip)};
}

MagneticDisturbance::Assessment MagneticDisturbance::assess(const FieldGeometry& stride) const {
  Assessment a;
  a.field_deviation_ut = std::abs(stride.field_ut - reference_.field_ut);
  a.dip_deviation_rad = std::abs(stride.dip_rad - reference_.dip_rad);
  a.severity = std::max(a.field_deviation_ut / settings_.max_field_deviation_ut,
                        a.dip_deviation_rad / settings_.max_dip_deviation_rad);
  // NaN readings count as disturbed: nothing about them can be trusted.
  a.disturbed = !(a.severity <= 1);
  return a;
}

}  // namespace pdr
