#include "core/resampler.hpp"

#include <stdexcept>

namespace pdr {

Resampler::Resampler(double output_rate_hz, double max_gap_s) : rate_hz_(output_rate_hz), max_gap_s_(max_gap_s) {
  if (!(output_rate_hz > 0 && output_rate_hz <= kMaxRate_hz) || !std::isfinite(max_gap_s) || !(max_gap_s > 0)) {
    throw std::invalid_argument("resampler rate (up to 1 MHz) and maximum gap must be positive and finite");
  }
}

Resampler::Step Resampler::classify(double t_s) const {
  if (!std::isfinite(t_s) || std::abs(t_s) > kMaxAbsTime_s) return Step::Rejected;
  if (!last_) return Step::Started;
  if (!(t_s > last_->t_s)) return Step::Rejected;
  return t_s - last_->t_s > max_gap_s_ ? Step::AfterGap : Step::Continued;
}

}  // namespace pdr
