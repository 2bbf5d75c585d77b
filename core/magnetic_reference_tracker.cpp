#include "core/magnetic_reference_tracker.hpp"

#include <algorithm>
#include <cmath>

#include "core/error_stats.hpp"

namespace pdr {

MagneticReferenceTracker::MagneticReferenceTracker(const MagneticReferenceTrackerSettings& settings)
    : settings_(settings), strides_(settings.window_strides) {}

void MagneticReferenceTracker::add(const FieldGeometry& stride) {
  if (std::isfinite(stride.field_ut) && std::isfinite(stride.dip_rad)) strides_.push_back(stride);
}

std::optional<MagneticReference> MagneticReferenceTracker::reference() const {
  if (strides_.size() < std::max<std::size_t>(settings_.min_strides, 1)) return std::nullopt;
  std::vector<double> fields, dips;
  for (std::size_t i = 0; i < strides_.size(); ++i) {
    fields.push_back(strides_[i].field_ut);
    dips.push_back(strides_[i].dip_rad);
  }
  return MagneticReference{percentile(std::move(fields), 50), percentile(std::move(dips), 50)};
}

}  // namespace pdr
