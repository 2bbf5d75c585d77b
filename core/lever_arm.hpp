#pragma once
// The phone is not on the axis the walker turns about. Held in front for reading, it sits some
// 0.3 m ahead of the body's vertical axis, so in a turn it also sweeps sideways: a point r ahead
// of a body moving at v while turning at omega moves at atan(r * omega / v) from the direction
// the body (and the phone's top) points, towards the turn. On tyrex-attitude's Texting walks the
// captured phone's displacement over a stride leads its pointing direction in proportion to
// the turn rate (both walkers), which is this lead at walking speed. At the ear and in the
// swinging hand tyrex shows no lead that holds for both walkers, and in a pocket the front one
// leads and the back one lags (ahead of and behind the hip), which the recogniser does not tell
// apart: those poses have none.
//
// Summed over a turn the leads add up to r times the change of the forward vector, so a track
// headed with them follows the phone and stays within 2 r of one headed without.

#include <array>
#include <optional>
#include <span>

#include "core/imu_frame.hpp"
#include "core/motion_mode.hpp"

namespace pdr {

struct LeverArmSettings {
  // Metres the phone is ahead of the walker's vertical turning axis, indexed by Pose (Holding,
  // Calling, Swinging, Pocket). Holding: about where a phone is read while walking.
  std::array<double, 4> forward_m{0.3, 0, 0, 0};
};
inline const LeverArmSettings kDefaultLeverArmSettings{};

/// Clockwise (seen from above) rotation rate about the frames' mean acceleration direction,
/// rad/s: the walker's turn rate while the phone is held still against the body. nullopt
/// without gyroscope frames or without an up (up_from_mean_acc: a non-finite acceleration, a
/// mean under 1 m/s^2).
std::optional<double> turn_rate_rad_s(std::span<const ImuFrame> frames);

/// Clockwise angle from the direction the phone points to the direction it moves, radians:
/// atan(forward_m * turn_rate / speed). 0 for a speed that is not positive and finite.
double lever_arm_lead_rad(double forward_m, double turn_rate_rad_s, double speed_m_s);

}  // namespace pdr
