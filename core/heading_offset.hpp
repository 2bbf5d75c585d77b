#pragma once
// Heading-offset method (the paper's choice for Holding and Calling): the heading of a
// device axis that is fixed relative to the walker while the pose is stable, minus the
// offset between that axis and the walking direction. The offset is learnt while the pose
// is stable, as the circular mean of (device axis heading - an independent per-stride
// walking direction), and re-learnt from scratch when the pose changes. Both headings come
// from the same earth axes, so a disturbed magnetic field cancels out of the offset.
//
// The followed axis: Holding, the top of the screen (+y); Calling, the bottom of the phone
// (-y, at the mouth). Both point roughly forward, so their offset starts from a prior of
// zero worth prior_strides strides (on tyrex-attitude, +y and -y alone are within 9 degrees
// of the walking direction at the median, better than any per-stride reference). Swinging
// and Pocket: the most horizontal device axis when the pose starts, with no prior.

#include <Eigen/Core>
#include <optional>

#include "core/attitude.hpp"
#include "core/motion_mode.hpp"

namespace pdr {

struct HeadingOffsetSettings {
  int window_strides = 20;  // strides: the offset averages about this many latest ones
  int prior_strides = 10;   // strides: weight of the zero-offset prior (Holding, Calling)
};
inline constexpr HeadingOffsetSettings kDefaultHeadingOffsetSettings{};

class HeadingOffset {
 public:
  explicit HeadingOffset(const HeadingOffsetSettings& settings = kDefaultHeadingOffsetSettings);

  void reset();

  /// One stride: `axes` are the stride's earth axes, `walking_reference_rad` an independent
  /// walking heading for this stride (clockwise from the axes' north) or nullopt. Returns the
  /// offset-corrected heading, radians clockwise from the axes' north, or nullopt while no
  /// offset has been learnt in this pose or the device axis is vertical.
  std::optional<double> update(Pose pose, const EarthAxes& axes,
                               std::optional<double> walking_reference_rad);

  struct State {
    Eigen::Vector3d device_axis{0, 1, 0};  // the device axis followed in this pose
    std::optional<double> offset_rad;      // device axis heading minus walking heading
    int strides_learnt = 0;                // references averaged since the pose changed
  };
  State state() const;

 private:
  HeadingOffsetSettings settings_;
  std::optional<Pose> pose_;
  Eigen::Vector3d device_axis_{0, 1, 0};
  Eigen::Vector2d offset_sum_{0, 0};  // exponentially weighted (cos, sin) of the offset
  int strides_learnt_ = 0;
};

}  // namespace pdr
