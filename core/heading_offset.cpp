#include "core/heading_offset.hpp"

#include <algorithm>
#include <cmath>

#include "core/angle.hpp"

namespace pdr {

HeadingOffset::HeadingOffset(const HeadingOffsetSettings& settings) : settings_(settings) {
  settings_.window_strides = std::max(1, settings_.window_strides);
  settings_.prior_strides = std::clamp(settings_.prior_strides, 0, settings_.window_strides);
}

void HeadingOffset::reset() {
  pose_.reset();
  device_axis_ = Eigen::Vector3d::UnitY();
  offset_sum_.setZero();
  strides_learnt_ = 0;
}

std::optional<double> HeadingOffset::update(Pose pose, const EarthAxes& axes,
                                            std::optional<double> walking_reference_rad) {
  if (pose_ != pose) {
    reset();
    pose_ = pose;
    if (pose == Pose::Holding || pose == Pose::Calling) {
      device_axis_ = Eigen::Vector3d(0, pose == Pose::Holding ? 1 : -1, 0);
      strides_learnt_ = settings_.prior_strides;
      offset_sum_ = Eigen::Vector2d(strides_learnt_ > 0 ? 1 : 0, 0);
    } else {
      // The most horizontal device axis: its heading is the best conditioned. Its sign does
      // not matter, the offset absorbs it.
      Eigen::Index axis = 0;
      axes.up.cwiseAbs().minCoeff(&axis);
      device_axis_ = Eigen::Vector3d::Unit(axis);
    }
  }
  const auto device_heading = heading_of(axes, device_axis_);
  if (!device_heading) return std::nullopt;
  if (walking_reference_rad && std::isfinite(*walking_reference_rad)) {
    const double offset = wrap_angle(*device_heading - *walking_reference_rad);
    // Running mean over the first strides, exponential once the window is full.
    strides_learnt_ = std::min(strides_learnt_ + 1, settings_.window_strides);
    const double weight = 1.0 / strides_learnt_;
    offset_sum_ = (1 - weight) * offset_sum_ + weight * Eigen::Vector2d(std::cos(offset), std::sin(offset));
  }
  const auto offset = state().offset_rad;
  if (!offset) return std::nullopt;
  return wrap_angle(*device_heading - *offset);
}

HeadingOffset::State HeadingOffset::state() const {
  State s;
  s.device_axis = device_axis_;
  s.strides_learnt = strides_learnt_;
  if (strides_learnt_ > 0 && offset_sum_.norm() > 1e-6) s.offset_rad = std::atan2(offset_sum_.y(), offset_sum_.x());
  return s;
}

}  // namespace pdr
