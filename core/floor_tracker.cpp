#include "core/floor_tracker.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace pdr {

namespace {

// The smoothed height is kept this often: a few dozen values span still_s.
constexpr double kKeep_s = 0.25;

// Height difference in the international standard atmosphere, metres.
double height_above(double pressure_hpa, double reference_hpa) {
  return 44330.0 * (1.0 - std::pow(pressure_hpa / reference_hpa, 1.0 / 5.255));
}

std::size_t kept_capacity(const FloorTrackerSettings& s) {
  const bool valid = s.floor_height_m >= 1 && s.floor_height_m <= 20 && s.smoothing_s >= 0.1 && s.smoothing_s <= 600 &&
                     s.still_s >= 0.1 && s.still_s <= 600 && s.drift_s >= 0.1 && s.drift_s <= 600 &&
                     s.max_gap_s >= 0.1 && s.max_gap_s <= 600 && s.change_margin >= 0 && s.change_margin <= 0.4 &&
                     s.level_band >= 0 && s.level_band <= 0.45 && s.still_band_m >= 0 &&
                     s.still_band_m <= 0.4 * s.floor_height_m;
  if (!valid) throw std::invalid_argument("floor tracker: a setting is out of its range");
  return static_cast<std::size_t>(std::ceil(s.still_s / kKeep_s)) + 1;
}

}  // namespace

FloorTracker::FloorTracker(const FloorTrackerSettings& settings, int start_floor)
    : settings_(settings), recent_(kept_capacity(settings)) {
  reset(start_floor);
}

void FloorTracker::reset(int floor) {
  floor_ = anchor_floor_ = std::clamp(floor, -kMaxFloorNumber, kMaxFloorNumber);
  anchor_m_ = smoothed_m_ = 0;
  reference_hpa_.reset();
  last_t_s_.reset();
  recent_.clear();
  next_keep_t_s_ = 0;
}

std::optional<FloorChange> FloorTracker::push(double t_s, double pressure_hpa) {
  if (!std::isfinite(t_s) || !plausible(pressure_hpa)) return std::nullopt;
  if (!reference_hpa_) reference_hpa_ = pressure_hpa;
  const double h = height_above(pressure_hpa, *reference_hpa_);
  const double dt = last_t_s_ ? t_s - *last_t_s_ : 0;
  if (!last_t_s_ || dt < 0 || dt > settings_.max_gap_s) {
    smoothed_m_ = h;
    recent_.clear();
    next_keep_t_s_ = t_s;
  } else {
    smoothed_m_ += (h - smoothed_m_) * dt / (settings_.smoothing_s + dt);
  }
  last_t_s_ = t_s;
  if (t_s >= next_keep_t_s_) {
    recent_.push_back(Eigen::Vector2d(t_s, smoothed_m_));
    next_keep_t_s_ = t_s + kKeep_s;
  }

  std::optional<FloorChange> change;
  const double H = settings_.floor_height_m;
  const double storeys = anchor_floor_ + (smoothed_m_ - anchor_m_) / H;
  if (std::abs(storeys - floor_) > 0.5 + settings_.change_margin) {
    const int to = static_cast<int>(std::lround(std::clamp<double>(storeys, -kMaxFloorNumber, kMaxFloorNumber)));
    if (to != floor_) change = FloorChange{t_s, floor_, to};
    floor_ = to;
  }
  follow_level(std::max(dt, 0.0));
  return change;
}

// Once the height holds still near the floor's expected level, that level is the floor's: on
// arrival it is taken as measured, and while the walker stays it follows the weather.
void FloorTracker::follow_level(double dt_s) {
  if (!still()) return;
  const double H = settings_.floor_height_m;
  const double expected_m = anchor_m_ + (floor_ - anchor_floor_) * H;
  const double off_m = smoothed_m_ - expected_m;
  if (std::abs(off_m) > settings_.level_band * H) return;
  if (floor_ != anchor_floor_) {
    anchor_floor_ = floor_;
    anchor_m_ = smoothed_m_;
  } else {
    anchor_m_ += off_m * dt_s / (settings_.drift_s + dt_s);
  }
}

bool FloorTracker::still() const {
  if (recent_.size() < 2 || recent_.back().x() - recent_.front().x() < settings_.still_s - kKeep_s) return false;
  double lo = recent_.front().y(), hi = lo;
  for (std::size_t i = 1; i < recent_.size(); ++i) {
    lo = std::min(lo, recent_[i].y());
    hi = std::max(hi, recent_[i].y());
  }
  return hi - lo <= settings_.still_band_m;
}

double FloorTracker::vertical_rate_m_s() const {
  if (recent_.size() < 2) return 0;
  const double span_s = recent_.back().x() - recent_.front().x();
  if (span_s < settings_.still_s - kKeep_s) return 0;
  return (recent_.back().y() - recent_.front().y()) / span_s;
}

}  // namespace pdr
