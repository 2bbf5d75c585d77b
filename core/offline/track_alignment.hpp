#pragma once
// Comparing an estimated 2-D track with a true one: interpolation in time and the one constant
// rotation between the two frames (e.g. a motion-capture room's x axis and north).

#include <Eigen/Core>
#include <span>
#include <vector>

#include "core/recording.hpp"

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

/// An estimated track against the truth from a common start: displacements from the start, of
/// the estimate and of the truth at the same times, matched by index, the start points, and the
/// distance the truth covers between the compared times.
struct TrackComparison {
  std::vector<Eigen::Vector2d> estimated, truth;
  Eigen::Vector2d estimated_start{0, 0}, truth_start{0, 0};
  double distance_m = 0;
};

/// A track that starts on the first of `landmarks`, against the others (the track at each
/// landmark's time minus `landmark_minus_track_s`). Empty for fewer than two landmarks. The track
/// must not be empty.
TrackComparison compare_at_landmarks(const std::vector<TimedPoint>& track, std::span<const Landmark> landmarks,
                                     double landmark_minus_track_s);

/// A track against a continuous truth on the same clock (motion capture): both from the later of
/// their first times, compared at each later point of the track within the truth's time span.
/// Neither may be empty.
TrackComparison compare_with_capture(const std::vector<TimedPoint>& track, const std::vector<TimedPoint>& capture);

/// The distance, point by point (metres), between each estimated displacement rotated
/// counter-clockwise by `angle_rad` and the true one: the track errors after that alignment
/// (0 for the absolute heading, fit_rotation(c.estimated, c.truth) for one fitted rotation).
std::vector<double> aligned_errors_m(const TrackComparison& c, double angle_rad);

}  // namespace pdr
