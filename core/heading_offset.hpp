#pragma once
// Heading-offset method (the paper's choice for Holding and Calling): the heading of a
// device direction that is fixed relative to the walker while the pose is stable. The offset
// between the device and the walking direction is learnt while the pose is stable and
// re-learnt from scratch when the pose changes.
//
// The offset is learnt as a direction in device axes, not as an angle about one device
// axis: each reference stride's walking direction (an independent per-stride estimate) is
// expressed in device axes, and the learnt forward vector is their running mean. Its
// heading is then the walker's heading, whatever the pose: at the ear (Calling) the phone's
// long axis is close to vertical (tyrex-attitude Phoning), so the heading of any
// single device axis swings with every small tilt, while the learnt forward vector stays
// near horizontal, where neither pitch nor roll of the phone move its heading. Both the
// reference and the device direction come from the same earth axes, so a disturbed magnetic
// field cancels out of the learnt vector.
//
// Prior: Holding, the top of the screen (+y) points forward; Calling, the bottom of the
// phone (-y, at the mouth) points forward and down: its horizontal part when the pose
// starts. Each is worth prior_strides strides (on tyrex-attitude Texting, +y alone stays
// close to the walking direction). Swinging and Pocket have no prior of
// their own: when the walker's heading is known as the pose starts (carried across the change
// by the gyroscope), their forward vector starts as that heading's direction, worth
// prior_strides strides. Otherwise the first reference stride would set it alone, and a
// single stride's PCA-GA is tens of degrees off: a pose read wrongly for a few windows (a
// pocket walk's first windows read as Calling) then turned the whole walk.

#include <Eigen/Core>
#include <optional>

#include "core/attitude.hpp"
#include "core/motion_mode.hpp"

namespace pdr {

struct HeadingOffsetSettings {
  int window_strides = 100;  // strides: the forward vector averages about this many latest ones
  int prior_strides = 10;    // strides: weight of the pose's prior (Holding, Calling)
};
inline constexpr HeadingOffsetSettings kDefaultHeadingOffsetSettings{};

class HeadingOffset {
 public:
  explicit HeadingOffset(const HeadingOffsetSettings& settings = kDefaultHeadingOffsetSettings);

  void reset();

  /// One stride: `axes` are the stride's earth axes, `walking_reference_rad` an independent
  /// walking heading for this stride (clockwise from the axes' north) or nullopt,
  /// `carried_heading_rad` the walker's heading as known before this stride (same axes) or
  /// nullopt: it seeds a Swinging or Pocket pose that starts with this stride. Returns the
  /// heading of the learnt forward vector, radians clockwise from the axes' north, or nullopt
  /// while nothing has been learnt in this pose or the forward vector is vertical.
  std::optional<double> update(Pose pose, const EarthAxes& axes, std::optional<double> walking_reference_rad,
                               std::optional<double> carried_heading_rad = std::nullopt);

  struct State {
    std::optional<Eigen::Vector3d> forward_device;  // unit, device axes; nullopt: nothing learnt
    int strides_learnt = 0;                         // weight of the mean since the pose changed
  };
  State state() const;

  /// Every member that changes, for core/state_archive.
  template <class A>
  void visit_state(A& a) {
    a(pose_, forward_sum_, strides_learnt_);
  }

 private:
  HeadingOffsetSettings settings_;
  std::optional<Pose> pose_;
  Eigen::Vector3d forward_sum_{0, 0, 0};  // exponentially weighted mean forward, device axes
  int strides_learnt_ = 0;
};

}  // namespace pdr
