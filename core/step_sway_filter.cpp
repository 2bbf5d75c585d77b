#include "core/step_sway_filter.hpp"

#include <cmath>

namespace pdr {

StepSwayFilter::StepSwayFilter(const StepSwayFilterSettings& settings) : settings_(settings) {}

void StepSwayFilter::reset() { history_ = 0; }

double StepSwayFilter::filter(double t_s, double heading_deg, int steps) {
  const double gap_s = t_s - last_t_s_;
  const bool continues = history_ > 0 && gap_s > 0 && gap_s <= settings_.max_gap_s;
  last_t_s_ = t_s;
  if (steps != 1 || !std::isfinite(heading_deg) || !std::isfinite(t_s)) {
    history_ = 0;
    return heading_deg;
  }
  if (!continues) history_ = 0;
  double out = heading_deg;
  if (history_ == 2) {
    // The older headings on the newest one's turn, so that 359 and 1 average to 0, not 180.
    const double h1 = heading_deg + std::remainder(previous_deg_[0] - heading_deg, 360.0);
    const double h2 = heading_deg + std::remainder(previous_deg_[1] - heading_deg, 360.0);
    out = (3 * heading_deg + 2 * h1 - h2) / 4;
  }
  previous_deg_[1] = previous_deg_[0];
  previous_deg_[0] = heading_deg;
  if (history_ < 2) ++history_;
  return out;
}

}  // namespace pdr
