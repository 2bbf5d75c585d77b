#include "core/magnetic_reference_tracker.hpp"

#include <algorithm>
#include <cmath>

namespace pdr {

namespace {

double median_of(std::vector<double>& values) {
  const auto middle = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), middle, values.end());
  if (values.size() % 2 == 1) return *middle;
  return 0.5 * (*middle + *std::max_element(values.begin(), middle));
}

}  // namespace

MagneticReferenceTracker::MagneticReferenceTracker(const MagneticReferenceTrackerSettings& settings)
    : settings_(settings), strides_(settings.window_strides) {
  scratch_.reserve(settings.window_strides);
}

void MagneticReferenceTracker::add(const FieldGeometry& stride) {
  if (std::isfinite(stride.field_ut) && std::isfinite(stride.dip_rad)) strides_.push_back(stride);
}

std::optional<MagneticReference> MagneticReferenceTracker::reference() const {
  if (strides_.size() < std::max<std::size_t>(settings_.min_strides, 1)) return std::nullopt;
  MagneticReference r;
  scratch_.clear();
  for (std::size_t i = 0; i < strides_.size(); ++i) scratch_.push_back(strides_[i].field_ut);
  r.field_ut = median_of(scratch_);
  scratch_.clear();
  for (std::size_t i = 0; i < strides_.size(); ++i) scratch_.push_back(strides_[i].dip_rad);
  r.dip_rad = median_of(scratch_);
  return r;
}

}  // namespace pdr
