#include "core/map_matcher.hpp"

#include <algorithm>
#include <cmath>

#include "core/angle.hpp"

namespace pdr {

namespace {

// Tries to place a particle where a condition holds before giving up on that one.
constexpr int kPlacementTries = 50;
// A stride scale outside this range is not a walker's, nor a stride longer than this (metres).
constexpr double kMinScale = 0.5, kMaxScale = 2.0;
constexpr double kMaxStride_m = 5.0;

}  // namespace

MapMatcher::MapMatcher(std::shared_ptr<const FloorPlan> plan, const MapMatcherSettings& settings)
    : plan_(std::move(plan)), settings_(settings), random_(settings.seed) {
  settings_.particles = std::max(settings_.particles, 1);
  settings_.particles_without_fix = std::max(settings_.particles_without_fix, settings_.particles);
}

void MapMatcher::draw_start_states(Particle& p) {
  std::normal_distribution<double> unit(0.0, 1.0);
  p.offset_rad = deg_to_rad(settings_.offset_sigma_deg) * unit(random_);
  p.scale = std::clamp(1.0 + settings_.scale_sigma * unit(random_), kMinScale, kMaxScale);
  p.weight = 1.0 / settings_.particles;
}

// A point drawn around xy that the walker could reach from xy without passing a wall.
Eigen::Vector2d MapMatcher::corridor_point_near(const Eigen::Vector2d& xy, double sigma_m) {
  std::normal_distribution<double> unit(0.0, 1.0);
  for (int t = 0; t < kPlacementTries; ++t) {
    const Eigen::Vector2d candidate = xy + sigma_m * Eigen::Vector2d(unit(random_), unit(random_));
    if (plan_->crossing(xy, candidate) == WallKind::none) return candidate;
  }
  return xy;
}

void MapMatcher::start_at(const Eigen::Vector2d& xy, double sigma_m) {
  particles_.clear();
  if (!xy.allFinite()) return;
  particles_.assign(static_cast<std::size_t>(settings_.particles), {});
  const double sigma = std::isfinite(sigma_m) && sigma_m > 0 ? sigma_m : 0.0;
  for (auto& p : particles_) {
    p.xy = corridor_point_near(xy, sigma);
    draw_start_states(p);
  }
}

void MapMatcher::start_anywhere() {
  particles_.clear();
  const Eigen::Vector2d lo = plan_->walls().min_corner(), hi = plan_->walls().max_corner();
  std::uniform_real_distribution<double> ux(lo.x(), hi.x()), uy(lo.y(), hi.y());
  const std::size_t wanted = static_cast<std::size_t>(settings_.particles_without_fix);
  // Stops on a plan with no corridor (or a tiny one) rather than searching for ever.
  for (std::size_t tries = 0; particles_.size() < wanted && tries < wanted * kPlacementTries; ++tries) {
    const Eigen::Vector2d candidate(ux(random_), uy(random_));
    if (!plan_->in_corridor(candidate)) continue;
    Particle p;
    p.xy = candidate;
    draw_start_states(p);
    particles_.push_back(p);
  }
  for (auto& p : particles_) p.weight = 1.0 / static_cast<double>(particles_.size());
}

void MapMatcher::on_stride(double length_m, double heading_deg) {
  if (particles_.empty() || !(length_m >= 0 && length_m <= kMaxStride_m) || !std::isfinite(heading_deg)) return;
  std::normal_distribution<double> unit(0.0, 1.0);
  const double heading_rad = deg_to_rad(heading_deg);
  const double drift_rad = deg_to_rad(settings_.offset_drift_deg);
  const double noise_rad = deg_to_rad(settings_.heading_sigma_deg);
  moved_ = particles_;
  double total = 0;
  for (auto& p : moved_) {
    p.offset_rad += drift_rad * unit(random_);
    p.scale = std::clamp(p.scale + settings_.scale_drift * unit(random_), kMinScale, kMaxScale);
    const double length = std::max(0.0, length_m * p.scale * (1.0 + settings_.stride_sigma * unit(random_)));
    const double psi = heading_rad + p.offset_rad + noise_rad * unit(random_);
    const Eigen::Vector2d to = p.xy + length * Eigen::Vector2d(std::sin(psi), std::cos(psi));
    switch (plan_->crossing(p.xy, to)) {
      case WallKind::outline: p.weight = 0; break;
      case WallKind::room: p.weight *= settings_.door_probability; break;
      case WallKind::none: break;
    }
    p.xy = to;
    total += p.weight;
  }
  if (!(total > 0)) {
    // Every hypothesis met a wall: the walker is where none of them could be. Start again around
    // where they were; the stride is lost.
    ++recoveries_;
    restart_around(estimate().xy, settings_.recovery_spread_m);
    return;
  }
  for (auto& p : moved_) p.weight /= total;
  particles_.swap(moved_);
  resample();
}

// The particles spread around xy again, each keeping what it learnt of north and the stride.
void MapMatcher::restart_around(const Eigen::Vector2d& xy, double sigma_m) {
  for (auto& p : particles_) {
    p.xy = corridor_point_near(xy, sigma_m);
    p.weight = 1.0 / static_cast<double>(particles_.size());
  }
}

FixVerdict MapMatcher::on_fix(const Eigen::Vector2d& xy, double sigma_m) {
  if (!xy.allFinite() || !(sigma_m > 0 && std::isfinite(sigma_m))) return FixVerdict::inconsistent_left;
  if (particles_.empty()) {
    start_at(xy, sigma_m);
    return FixVerdict::taken;
  }
  const MatchedPosition now = estimate();
  const double joint_sigma_m = std::hypot(sigma_m, now.spread_m);
  if ((now.xy - xy).norm() > settings_.fix_gate_sigmas * joint_sigma_m) {
    if (!settings_.take_inconsistent_fixes) return FixVerdict::inconsistent_left;
    restart_around(xy, sigma_m);  // believed over the walk
    return FixVerdict::inconsistent_taken;
  }
  double total = 0;
  for (auto& p : particles_) {
    p.weight *= std::exp(-0.5 * (p.xy - xy).squaredNorm() / (sigma_m * sigma_m));
    total += p.weight;
  }
  if (!(total > 0)) {  // every particle many sigmas from a fix the estimate is near
    restart_around(xy, sigma_m);
    return FixVerdict::taken;
  }
  for (auto& p : particles_) p.weight /= total;
  resample();
  return FixVerdict::taken;
}

// Systematic resampling once the effective number of particles falls below half, or once the
// many particles of a start without a fix have converged and need not all be kept.
void MapMatcher::resample() {
  double sum_squares = 0;
  for (const auto& p : particles_) sum_squares += p.weight * p.weight;
  const bool shrink = particles_.size() > static_cast<std::size_t>(settings_.particles) && estimate().converged;
  if (1.0 / sum_squares >= 0.5 * static_cast<double>(particles_.size()) && !shrink) return;
  const std::size_t count = shrink ? static_cast<std::size_t>(settings_.particles) : particles_.size();
  moved_.clear();
  const double step = 1.0 / static_cast<double>(count);
  double target = std::uniform_real_distribution<double>(0.0, step)(random_);
  double cumulative = particles_.front().weight;
  std::size_t i = 0;
  for (std::size_t k = 0; k < count; ++k, target += step) {
    while (cumulative < target && i + 1 < particles_.size()) cumulative += particles_[++i].weight;
    moved_.push_back(particles_[i]);
    moved_.back().weight = step;
  }
  particles_.swap(moved_);
}

MatchedPosition MapMatcher::estimate() const {
  MatchedPosition m;
  if (particles_.empty()) return m;
  // Offsets stay within a few tens of degrees of zero, so their plain mean is their mean angle.
  m.stride_scale = 0;
  double offset_rad = 0;
  for (const auto& p : particles_) {
    m.xy += p.weight * p.xy;
    m.stride_scale += p.weight * p.scale;
    offset_rad += p.weight * p.offset_rad;
  }
  m.heading_offset_deg = rad_to_deg(offset_rad);
  double variance = 0;
  for (const auto& p : particles_) variance += p.weight * (p.xy - m.xy).squaredNorm();
  m.spread_m = std::sqrt(variance);
  m.converged = m.spread_m < settings_.converged_spread_m;
  return m;
}

}  // namespace pdr
