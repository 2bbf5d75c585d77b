#include "core/gravity_sign.hpp"

#include <cmath>

namespace pdr {

void GravitySign::add(const Eigen::Vector3d& gravity, const Eigen::Vector3d& field) {
  // The Earth's field is 22 to 67 uT everywhere; one outside is a magnet's or steel's nearby,
  // which points anywhere.
  const double strength = field.norm();
  if (!(strength >= kMinEarthFieldUt && strength <= kMaxEarthFieldUt)) return;
  const double norms = gravity.norm() * strength;
  if (!std::isfinite(norms) || norms <= 0) return;
  sum_cosine_ += gravity.dot(field) / norms;
  ++pairs_;
}

void GravitySign::merge(const GravitySign& other) {
  sum_cosine_ += other.sum_cosine_;
  pairs_ += other.pairs_;
}

int GravitySign::sign(bool northern, const GravitySignSettings& settings) const {
  if (pairs_ < settings.min_pairs) return 0;
  const double c = mean_cosine();
  if (std::abs(c) < settings.min_mean_cosine) return 0;
  // North: the field points down, against gravity read as up.
  const bool against = c < 0;
  return against == northern ? 1 : -1;
}

}  // namespace pdr
