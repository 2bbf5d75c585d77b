#pragma once
// Walking direction over one stride from the principal axes of the accelerations (and, for a
// swinging arm, of the rotation rate).
//  - Traditional PCA: the first principal axis of the horizontal accelerations (earth
//    frame). It gives a line, not a direction: the 180-degree ambiguity is resolved against
//    a reference heading supplied by the caller.
//  - PCA-GA (the paper's eq. 6-8 and 11-12): PCA of the 3-axis accelerations in device
//    axes; walking accelerates the phone forward and up, so the third (smallest) eigenvector
//    is the walker's right vector. Its sign is resolved per pose, then it is projected onto
//    the horizontal plane and the heading is the signed angle from east to it.
//  - Swing axis (Swinging, beyond the paper): the same right vector from the gyroscope's
//    principal axis (see swing_axis_heading).

#include <Eigen/Core>
#include <optional>
#include <span>

#include "core/attitude.hpp"
#include "core/imu_frame.hpp"
#include "core/motion_mode.hpp"

namespace pdr {

/// First principal axis of one stride's horizontal accelerations, given as (east, north)
/// components in m/s^2 (the caller rotates them with whichever attitude it trusts), as a
/// heading in radians clockwise from north: of the two opposite headings, the one nearer
/// `reference_heading_rad`. nullopt for fewer than 3 samples, non-finite values, or an
/// isotropic horizontal spread (no axis).
std::optional<double> pca_heading(std::span<const Eigen::Vector2d> horizontal_acc_en, double reference_heading_rad);

/// How PCA-GA's right vector got its sign.
enum class AmbiguityCue {
  ScreenForward,  // Holding: the top of the screen (+y) points forward
  MouthForward,   // Calling: the bottom of the phone (-y, at the mouth) points forward
  ArmSwing,       // Swinging: the arm's rotation against the vertical acceleration
  ThighFlexion,   // Pocket: the thigh flexes (swings forward) faster than it extends
};
AmbiguityCue ambiguity_cue(Pose pose);

struct PcaGaResult {
  Eigen::Vector3d right{1, 0, 0};        // unit right vector, device axes, sign resolved
  double heading_rad = 0;                // walking heading, clockwise from the axes' north
  Eigen::Vector3d eigenvalues{0, 0, 0};  // (m/s^2)^2, descending
  AmbiguityCue cue = AmbiguityCue::ScreenForward;
  bool flipped = false;   // the raw third eigenvector was reversed by the cue
  double cue_margin = 0;  // cue strength in [0, 1]: near 0 = the sign was a coin toss
  // ThighFlexion only: the ArmSwing cue's verdict on the same right vector, and its margin. In a
  // front pocket the two agree on nearly all of tyrex-attitude's strides, in a back pocket on
  // half or fewer, where the ArmSwing cue reversed is the better one: RightVectorVote tells the two
  // pockets apart by it.
  bool arm_swing_agrees = true;
  double arm_swing_margin = 0;
};

/// PCA-GA over one stride. `axes` are the stride's earth axes (up from the same stride).
/// nullopt for fewer than 3 frames, non-finite readings, or a right vector nearly vertical.
/// The ArmSwing and ThighFlexion cues need gyroscope frames; without them the sign is left as
/// computed.
std::optional<PcaGaResult> pca_ga_heading(std::span<const ImuFrame> frames, const EarthAxes& axes, Pose pose);

/// Swinging, beyond the paper: the arm swings like a pendulum about the walker's right axis
/// through the shoulder, so the principal axis of the gyroscope's rate over a stride (of its
/// second moment) is the right vector, whichever way the hand grips the phone. It is projected
/// onto the horizontal plane and signed by the ArmSwing cue; `eigenvalues` are the rate's,
/// (rad/s)^2. On tyrex-attitude's NoDist Swinging walks its heading error is a fraction of
/// PCA-GA's (docs/accuracy.md). nullopt with fewer than 3 gyroscope
/// frames, non-finite accelerations, no rotation, or an axis within 6 degrees of vertical.
std::optional<PcaGaResult> swing_axis_heading(std::span<const ImuFrame> frames, const EarthAxes& axes);

}  // namespace pdr
