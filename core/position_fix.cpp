#include "core/position_fix.hpp"

#include <cmath>
#include <stdexcept>

namespace pdr {

FixOutcome fuse_fix(const Eigen::Vector2d& east_north_m, double variance_m2, const PositionFix& fix,
                    const FixSettings& settings) {
  if (!(fix.sigma_m > 0) || !std::isfinite(fix.sigma_m) || !fix.east_north_m.allFinite()) {
    throw std::invalid_argument("fix: a finite position and a positive uncertainty");
  }
  const double walk = std::isfinite(variance_m2) && variance_m2 > 0 ? variance_m2 : 0;
  const double measured = fix.sigma_m * fix.sigma_m;
  FixOutcome out;
  out.distance_m = (fix.east_north_m - east_north_m).norm();
  out.inconsistent = out.distance_m > settings.gate_sigmas * std::sqrt(walk + measured);
  if (out.inconsistent) {
    out.taken = settings.take_inconsistent;
    out.east_north_m = out.taken ? fix.east_north_m : east_north_m;
    out.variance_m2 = out.taken ? measured : walk;
    return out;
  }
  const double gain = walk / (walk + measured);
  out.taken = true;
  out.east_north_m = east_north_m + gain * (fix.east_north_m - east_north_m);
  out.variance_m2 = walk * measured / (walk + measured);
  return out;
}

}  // namespace pdr
