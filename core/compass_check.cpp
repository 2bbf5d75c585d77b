#include "core/compass_check.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/angle.hpp"

namespace pdr {

CompassCheck::CompassCheck(const CompassCheckSettings& settings) : settings_(settings), window_(kMaxStrides) {
  const auto positive = [](double v) { return std::isfinite(v) && v > 0; };
  if (!positive(settings.window_s) || !positive(settings.min_span_rad) || !positive(settings.max_spread_rad)) {
    throw std::invalid_argument("compass check settings must be positive and finite");
  }
}

void CompassCheck::reset() {
  window_.clear();
  verdict_ = Verdict::Unjudged;
  spread_rad_ = 0;
}

void CompassCheck::add(double t_s, double gyro_rotation_rad, double north_rad) {
  if (!std::isfinite(t_s) || !std::isfinite(gyro_rotation_rad) || !std::isfinite(north_rad)) return;
  if (!window_.empty() && !(t_s > window_.back().t_s)) window_.clear();  // the clock went back
  window_.push_back({t_s, gyro_rotation_rad, north_rad});
  while (window_.front().t_s < t_s - settings_.window_s) window_.pop_front();
  judge();
}

void CompassCheck::judge() {
  double low = window_.front().gyro_rad, high = low;
  CircularMean north;
  for (std::size_t i = 0; i < window_.size(); ++i) {
    const Stride& s = window_[i];
    low = std::min(low, s.gyro_rad);
    high = std::max(high, s.gyro_rad);
    north.add(s.north_rad);
  }
  if (high - low < settings_.min_span_rad) return;  // straight on: nothing to judge by
  const double mean = north.value();
  double squares = 0;
  for (std::size_t i = 0; i < window_.size(); ++i) squares += std::pow(wrap_angle(window_[i].north_rad - mean), 2);
  spread_rad_ = std::sqrt(squares / static_cast<double>(window_.size()));
  verdict_ = spread_rad_ <= settings_.max_spread_rad ? Verdict::Consistent : Verdict::Inconsistent;
}

}  // namespace pdr
