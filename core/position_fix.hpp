#pragma once
// A position fix taken as a measurement: where somebody or something says the walker is (a QR
// code or NFC tag at a door, a tap on the map, the phone's own GNSS outside), with its
// uncertainty. The walk's position and the fix are weighed by their variances, as a Kalman
// filter's update does for one isotropic horizontal position: a fix far more certain than the
// walk moves it nearly onto the fix, a vague one barely moves it. A fix further from the walk
// than both uncertainties allow is inconsistent: one of the two is wrong, and a setting says
// which to believe.

#include <Eigen/Core>
#include <optional>

namespace pdr {

struct PositionFix {
  Eigen::Vector2d east_north_m{0, 0};  // in the walk's frame, metres
  double sigma_m = 1.0;                // 1-sigma horizontal uncertainty, metres
  std::optional<int> floor;            // the floor it is on, when it says
};

struct FixSettings {
  // Beyond this many joint sigmas (the fix's and the walk's together) a fix is inconsistent.
  double gate_sigmas = 3.0;
  // An inconsistent fix is taken (the walk starts again on it, as uncertain as the fix), or
  // left, the walk going on as it was.
  bool take_inconsistent = true;
};
inline constexpr FixSettings kDefaultFixSettings{};

/// What a fix did to the walk.
struct FixOutcome {
  Eigen::Vector2d east_north_m{0, 0};  // the position after it
  double variance_m2 = 0;              // and its variance (per axis)
  double distance_m = 0;               // how far the fix was from the walk before it
  bool inconsistent = false;
  bool taken = false;  // false only for an inconsistent fix that was left
};

/// The walk at `east_north_m` with variance `variance_m2`, and the fix. A fix whose sigma is not
/// a positive finite number, or whose position is not finite, is refused: std::invalid_argument.
FixOutcome fuse_fix(const Eigen::Vector2d& east_north_m, double variance_m2, const PositionFix& fix,
                    const FixSettings& settings = kDefaultFixSettings);

}  // namespace pdr
