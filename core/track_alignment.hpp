#pragma once
// Comparing an estimated 2-D track with a true one: interpolation in time and the one constant
// rotation between the two frames (e.g. a motion-capture room's x axis and north).

#include <Eigen/Core>
#include <vector>

namespace pdr {

struct TimedPoint {
  double t_s = 0;
  Eigen::Vector2d xy{0, 0};  // metres, (east, north) or a room frame
};

/// Linear interpolation of a time-ordered track at t_s, clamped to its ends. The track must not
/// be empty.
Eigen::Vector2d position_at(const std::vector<TimedPoint>& track, double t_s);

/// The angle (radians, counter-clockwise) of the rotation R that best maps `from` onto `to` in
/// the least-squares sense, both given as displacements from their own start point. Pairs are
/// matched by index; returns 0 for empty input.
double fit_rotation(const std::vector<Eigen::Vector2d>& from, const std::vector<Eigen::Vector2d>& to);

/// Rotates v counter-clockwise by angle_rad.
Eigen::Vector2d rotate(const Eigen::Vector2d& v, double angle_rad);

}  // namespace pdr
