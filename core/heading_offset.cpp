#include "core/heading_offset.hpp"

#include <algorithm>
#include <cmath>

#include "core/angle.hpp"

namespace pdr {

namespace {

// The horizontal unit vector at `heading_rad` (clockwise from the axes' north), device axes.
Eigen::Vector3d horizontal_direction(const EarthAxes& axes, double heading_rad) {
  return std::cos(heading_rad) * axes.north + std::sin(heading_rad) * axes.east;
}

// The pose's prior forward direction, device axes, horizontal; nullopt for none (see the header).
std::optional<Eigen::Vector3d> prior_forward(Pose pose, const EarthAxes& axes,
                                             std::optional<double> carried_heading_rad) {
  if (pose != Pose::Holding && pose != Pose::Calling) {
    if (!carried_heading_rad || !std::isfinite(*carried_heading_rad)) return std::nullopt;
    return horizontal_direction(axes, *carried_heading_rad);
  }
  const Eigen::Vector3d axis(0, pose == Pose::Holding ? 1 : -1, 0);
  const auto heading = heading_of(axes, axis);
  if (!heading) return std::nullopt;
  return horizontal_direction(axes, *heading);
}

}  // namespace

HeadingOffset::HeadingOffset(const HeadingOffsetSettings& settings) : settings_(settings) {
  settings_.window_strides = std::max(1, settings_.window_strides);
  settings_.prior_strides = std::clamp(settings_.prior_strides, 0, settings_.window_strides);
}

void HeadingOffset::reset() {
  pose_.reset();
  forward_sum_.setZero();
  strides_learnt_ = 0;
}

std::optional<double> HeadingOffset::update(Pose pose, const EarthAxes& axes,
                                            std::optional<double> walking_reference_rad,
                                            std::optional<double> carried_heading_rad) {
  if (pose_ != pose) {
    reset();
    pose_ = pose;
    if (const auto prior = prior_forward(pose, axes, carried_heading_rad); prior && settings_.prior_strides > 0) {
      forward_sum_ = *prior;
      strides_learnt_ = settings_.prior_strides;
    }
  }
  if (walking_reference_rad && std::isfinite(*walking_reference_rad)) {
    // Running mean over the first strides, exponential once the window is full.
    strides_learnt_ = std::min(strides_learnt_ + 1, settings_.window_strides);
    const double weight = 1.0 / strides_learnt_;
    forward_sum_ = (1 - weight) * forward_sum_ + weight * horizontal_direction(axes, *walking_reference_rad);
  }
  const auto forward = state().forward_device;
  if (!forward) return std::nullopt;
  return heading_of(axes, *forward);
}

HeadingOffset::State HeadingOffset::state() const {
  State s;
  s.strides_learnt = strides_learnt_;
  if (strides_learnt_ > 0 && forward_sum_.norm() > 1e-6) s.forward_device = forward_sum_.normalized();
  return s;
}

}  // namespace pdr
