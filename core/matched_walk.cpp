#include "core/matched_walk.hpp"

#include <algorithm>
#include <cmath>

namespace pdr {

namespace {

constexpr double kDegToRad = M_PI / 180.0;
// Metres: the least spread a matcher is started with, so that a resumed or carried position
// whose spread had collapsed still lets the particles find the corridor.
constexpr double kMinStartSigma_m = 1.0;

}  // namespace

void MatchedWalk::set_plan(std::shared_ptr<const FloorPlan> plan) {
  if (plan == plan_) return;
  if (matcher_) {
    recoveries_ += matcher_->recoveries();
    const MatchedPosition m = matcher_->estimate();
    last_xy_ = m.xy;
    last_sigma_m_ = m.spread_m;
  }
  matcher_.reset();
  plan_ = std::move(plan);
  if (plan_ && last_xy_) start_matcher();
}

void MatchedWalk::start_matcher() {
  matcher_.emplace(plan_, settings_);
  matcher_->start_at(*last_xy_, std::max(kMinStartSigma_m, last_sigma_m_));
}

FixVerdict MatchedWalk::on_fix(const Eigen::Vector2d& xy, double sigma_m) {
  if (!plan_) {
    if (!xy.allFinite() || !(sigma_m > 0 && std::isfinite(sigma_m))) return FixVerdict::inconsistent_left;
    last_xy_ = xy;
    last_sigma_m_ = sigma_m;
    return FixVerdict::taken;
  }
  if (!matcher_ && last_xy_) start_matcher();
  if (!matcher_) matcher_.emplace(plan_, settings_);
  return matcher_->on_fix(xy, sigma_m);
}

void MatchedWalk::match(PositionEvent& e, bool placed) {
  if (!plan_) return;
  const Eigen::Vector2d raw(e.east_m, e.north_m);
  if (e.steps == 0) {
    on_fix(raw, e.position_sigma_m);
  } else {
    if (!matcher_ && last_xy_) start_matcher();  // parked, or a fix before the plan
    if (!matcher_ || !matcher_->started()) {
      if (!matcher_) matcher_.emplace(plan_, settings_);
      if (placed) {
        // The walk's position before this stride: the stride taken back.
        const double a = e.heading_deg * kDegToRad;
        matcher_->start_at(raw - e.length_m * Eigen::Vector2d(std::sin(a), std::cos(a)),
                           std::max(kMinStartSigma_m, e.position_sigma_m));
      } else {
        matcher_->start_anywhere();
      }
    }
    matcher_->on_stride(e.length_m, e.heading_deg);
  }
  if (!matcher_->started()) return;  // a plan with no corridor: nothing to match against
  const MatchedPosition m = matcher_->estimate();
  e.unmatched_en = raw;
  e.east_m = m.xy.x();
  e.north_m = m.xy.y();
  e.position_sigma_m = m.spread_m;
}

void MatchedWalk::resume_at(const Eigen::Vector2d& xy, double sigma_m) {
  if (!xy.allFinite() || !std::isfinite(sigma_m)) return;
  last_xy_ = xy;
  last_sigma_m_ = sigma_m;
  if (matcher_) recoveries_ += matcher_->recoveries();
  matcher_.reset();
  if (plan_) start_matcher();
}

void MatchedWalk::park() {
  if (!matcher_ || !matcher_->started()) return;
  const MatchedPosition m = matcher_->estimate();
  recoveries_ += matcher_->recoveries();
  matcher_.reset();
  last_xy_ = m.xy;
  last_sigma_m_ = m.spread_m;
}

void MatchedWalk::restart() {
  if (matcher_) recoveries_ += matcher_->recoveries();
  matcher_.reset();
  last_xy_.reset();
}

std::optional<MatchedPosition> MatchedWalk::estimate() const {
  if (!matcher_ || !matcher_->started()) return std::nullopt;
  return matcher_->estimate();
}

}  // namespace pdr
